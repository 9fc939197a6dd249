#pragma once
// One small foreign horse per test binary (about 1500 vertices: a second to build), shared by the
// foreign-horse tests.

#include "varen/tools/foreign/horse.h"

namespace varen::testing {

inline tools::ForeignHorseOptions small_foreign_horse_options() {
  tools::ForeignHorseOptions options;
  options.target_vertices = 1500;
  options.mesher_radius = 0.04;
  options.mesher_distance = 0.003;
  options.remesh_iterations = 3;
  return options;
}

inline tools::ForeignAnatomy foreign_anatomy_of_seed(std::uint64_t seed) {
  tools::SynthRandom random(seed, {7});
  return tools::random_foreign_anatomy(random);
}

inline const tools::ForeignHorse& small_foreign_horse() {
  static const tools::ForeignHorse horse =
      tools::build_foreign_horse(foreign_anatomy_of_seed(3), small_foreign_horse_options());
  return horse;
}

}  // namespace varen::testing
