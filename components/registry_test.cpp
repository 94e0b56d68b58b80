// The generated message registry (lcmtypes/lcm_registry.py): channels, walks, enums agree with lcm-gen.
#include <gtest/gtest.h>

#include <detour/registry.hpp>

#include <set>
#include <string>
#include <vector>

namespace detour {
namespace {

template <class Msg>
std::vector<uint8_t> encoded(const Msg& m) {
  std::vector<uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

TEST(Registry, EveryTypeWalksWhatLcmGenEncodesAndRejectsTruncatedOrLongerBytes) {
  int types = 0;
  registry::for_each_type([&](const auto* tag) {
    using Msg = std::remove_cvref_t<decltype(*tag)>;
    ++types;
    Msg m{};
    std::vector<uint8_t> b = encoded(m);
    const auto size = static_cast<int>(b.size());
    EXPECT_TRUE(registry::Type<Msg>::well_formed(b.data(), size)) << Msg::getTypeName();
    EXPECT_FALSE(registry::Type<Msg>::well_formed(b.data(), size - 1)) << Msg::getTypeName();
    b.push_back(0);
    EXPECT_FALSE(registry::Type<Msg>::well_formed(b.data(), size + 1)) << Msg::getTypeName();
    EXPECT_EQ(registry::Type<Msg>::name, Msg::getTypeName());
  });
  EXPECT_EQ(types, static_cast<int>(std::tuple_size_v<registry::Types>));
}

TEST(Registry, AHugeDeclaredCountIsRejectedWithoutDecoding) {
  occupancy_grid_t g{};
  g.num_cells = 2, g.values = {0, 100};
  std::vector<uint8_t> b = encoded(g);
  const std::size_t count_at = b.size() - 2 - 4;  // num_cells precedes values[2]
  b[count_at] = 0x7f;
  EXPECT_FALSE(registry::Type<occupancy_grid_t>::well_formed(b.data(), static_cast<int>(b.size())));
}

TEST(Registry, ChannelsAreUniqueAndCarryTheirType) {
  std::set<std::string_view> seen;
  for (const auto& [ch, type] : registry::kChannels) {
    EXPECT_TRUE(seen.insert(ch).second) << ch;
    bool found = false;
    registry::for_each_type([&](const auto* tag) {
      using Msg = std::remove_cvref_t<decltype(*tag)>;
      if (registry::Type<Msg>::name == type) found = registry::carries<Msg>(ch);
    });
    EXPECT_TRUE(found) << ch << " " << type;
  }
  EXPECT_TRUE(registry::carries<occupancy_grid_t>(channel::kLocalMap));
  EXPECT_TRUE(registry::carries<occupancy_grid_t>(channel::kProjectedMap));
  EXPECT_FALSE(registry::carries<path_t>(channel::kLocalMap));
}

TEST(Registry, TheMasterModeIsTheMessageConstants) {
  using msg::master_status::Mode;
  EXPECT_EQ(static_cast<int8_t>(Mode::kIdle), int8_t{master_status_t::MODE_IDLE});
  EXPECT_EQ(static_cast<int8_t>(Mode::kAvoiding), int8_t{master_status_t::MODE_AVOIDING});
  EXPECT_EQ(static_cast<int8_t>(Mode::kAborted), int8_t{master_status_t::MODE_ABORTED});
  EXPECT_EQ(std::size(msg::master_status::kModeValues), 7u);
  EXPECT_EQ(msg::master_status::to_string(Mode::kReturning), "returning");
  EXPECT_EQ(msg::master_status::to_string(static_cast<Mode>(42)), "?");
  EXPECT_EQ(msg::run_event::to_string(msg::run_event::Event::kStartMission), "start_mission");
}

}  // namespace
}  // namespace detour
