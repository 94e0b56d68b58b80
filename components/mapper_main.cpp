// detour-mapper: the mapper node (mapper/mapper_node.hpp) on LCM: DEPTH_IMAGE frames into the OctoMap
// band, PROJECTED_MAP and LOCAL_MAP out, the map grown on MAP_REQUEST maximize_map.
#include <memory>

#include "components/runtime.hpp"
#include "mapper/mapper_node.hpp"

int main(int argc, char** argv) {
  std::unique_ptr<detour::MapperNode> node;
  detour::mapper::MapperOptions opts;
  return detour::component_main(
      argc, argv, "mapper", "OctoMap mapper: depth frames to the local 2-D map.",
      [&](detour::Component& c) { node = std::make_unique<detour::MapperNode>(c, opts); },
      [&](const detour::config::Document& d) { opts = detour::config::load<detour::mapper::MapperOptions>(d, "mapper"); });
}
