// The strict configuration: defaults, includes, --set, and one clear error per kind of mistake.
#include "components/core/config.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace detour::config {
namespace {

struct Rim {
  double width_m = 0.5;  // outer part of the inflation
  template <class V>
  void visit(V& v) {
    v.param("width_m", width_m, 0.0, 5.0, "m", "rim width");
  }
};

struct Opts {
  double step_m = 1.5;
  int iterations = 500;
  bool informed = true;
  std::string mode = "fixed";
  std::vector<double> center{0.0, 0.0};
  Rim rim;
  double d_corner_m = 6.0;
  double d_safe_m = 3.0;
  template <class V>
  void visit(V& v) {
    v.param("step_m", step_m, 0.01, 100.0, "m", "max extension per iteration");
    v.param("iterations", iterations, 1, 1000000, "", "iteration cap");
    v.param("informed", informed, "informed sampling");
    v.choice("mode", mode, {"fixed", "shrinking"}, "near radius rule");
    v.vec("center", center, 2, 3, -1e4, 1e4, "m", "centre");
    v.section("rim", rim);
    v.param("d_corner_m", d_corner_m, 0.0, 100.0, "m", "corner margin");
    v.param("d_safe_m", d_safe_m, 0.0, 100.0, "m", "safety distance");
  }
  std::string check() const { return d_corner_m >= d_safe_m ? "" : "d_corner_m must be >= d_safe_m"; }
};

std::string error_of(const std::string& yaml, const std::vector<std::string>& sets = {}) {
  try {
    Document d = Document::from_string(yaml, "scenario.yaml");
    for (const auto& s : sets) d.apply_set(s);
    Opts o;
    load(d.section("planner"), o);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Config, DefaultsAreValid) {
  Opts o;
  EXPECT_NO_THROW(validate(o));
}

TEST(Config, LoadsValuesAndKeepsDefaults) {
  Document d = Document::from_string("planner:\n  step_m: 2.5\n  rim: {width_m: 1}\n", "s.yaml");
  Opts o;
  load(d.section("planner"), o);
  EXPECT_DOUBLE_EQ(o.step_m, 2.5);
  EXPECT_DOUBLE_EQ(o.rim.width_m, 1.0);
  EXPECT_EQ(o.iterations, 500);
}

TEST(Config, UnknownKeyNamesFileLineAndKey) {
  std::string e = error_of("planner:\n  step_m: 2\n  stepp: 3\n");
  EXPECT_NE(e.find("scenario.yaml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("planner.stepp"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
}

TEST(Config, RepeatedKeyIsAnError) {
  std::string e = error_of("planner:\n  step_m: 2\n  iterations: 5\n  step_m: 3\n");
  EXPECT_NE(e.find("scenario.yaml:4"), std::string::npos) << e;
  EXPECT_NE(e.find("'step_m' given twice (first at line 2)"), std::string::npos) << e;
  EXPECT_NE(error_of("planner: {}\nplanner: {}\n").find("given twice"), std::string::npos);
}

TEST(Config, OutOfRangeNamesTheRange) {
  std::string e = error_of("planner:\n  step_m: -3\n");
  EXPECT_NE(e.find("scenario.yaml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("planner.step_m"), std::string::npos) << e;
  EXPECT_NE(e.find("[0.01, 100]"), std::string::npos) << e;
}

TEST(Config, WrongTypeIsAnError) {
  EXPECT_NE(error_of("planner:\n  iterations: lots\n").find("is not a int"), std::string::npos);
  EXPECT_NE(error_of("planner:\n  iterations: 2.5\n").find("planner.iterations"), std::string::npos);
  EXPECT_NE(error_of("planner:\n  informed: maybe\n").find("true or false"), std::string::npos);
  EXPECT_NE(error_of("planner:\n  mode: random\n").find("{fixed, shrinking}"), std::string::npos);
  EXPECT_NE(error_of("planner:\n  center: [1]\n").find("2 to 3 numbers"), std::string::npos);
  EXPECT_NE(error_of("planner: 3\n").find("must be a map"), std::string::npos);
}

TEST(Config, CrossFieldCheck) {
  std::string e = error_of("planner:\n  d_corner_m: 1\n");
  EXPECT_NE(e.find("d_corner_m must be >= d_safe_m"), std::string::npos) << e;
}

TEST(Config, SetOverridesAndIsNamedInErrors) {
  Document d = Document::from_string("planner:\n  step_m: 2\n", "s.yaml");
  d.apply_set("planner.step_m=4");
  d.apply_set("planner.rim.width_m=2");
  Opts o;
  load(d.section("planner"), o);
  EXPECT_DOUBLE_EQ(o.step_m, 4.0);
  EXPECT_DOUBLE_EQ(o.rim.width_m, 2.0);
  std::string e = error_of("planner: {}\n", {"planner.step_mm=4"});
  EXPECT_NE(e.find("--set planner.step_mm=4"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
  EXPECT_THROW(d.apply_set("novalue"), Error);
}

TEST(Config, MissingFileAndSyntaxError) {
  try {
    Document::load_file("/nonexistent/scenario.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/scenario.yaml: file not found"), std::string::npos);
  }
  auto dir = std::filesystem::temp_directory_path() / ("cfg_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "bad.yaml") << "planner:\n  step_m: [1, 2\n";
  try {
    Document::load_file((dir / "bad.yaml").string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("YAML syntax error"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(Config, IncludesMergeAndKeepSources) {
  auto dir = std::filesystem::temp_directory_path() / ("cfg_inc_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir / "parts");
  std::ofstream(dir / "parts" / "planner.yaml") << "planner:\n  step_m: 3\n  iterations: 100\n  bogus: 1\n";
  std::ofstream(dir / "scenario.yaml") << "include: [parts/planner.yaml]\nplanner:\n  step_m: 5\n";
  Document d = Document::load_file((dir / "scenario.yaml").string());
  EXPECT_EQ(d.section("planner").node()["iterations"].as<int>(), 100);
  EXPECT_EQ(d.section("planner").node()["step_m"].as<double>(), 5.0);
  Opts o;
  try {
    load(d.section("planner"), o);
    FAIL();
  } catch (const Error& e) {
    // The unknown key is reported where it really is: in the included file, line 4.
    EXPECT_NE(std::string(e.what()).find("parts/planner.yaml:4"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(Config, DumpAndDescribe) {
  Opts o;
  YAML::Node n = dump(o);
  EXPECT_EQ(n["rim"]["width_m"].as<double>(), 0.5);
  auto params = describe(o, "planner");
  ASSERT_FALSE(params.empty());
  EXPECT_EQ(params[0].key, "planner.step_m");
  EXPECT_EQ(params[0].range, "[0.01, 100]");
}

}  // namespace
}  // namespace detour::config
