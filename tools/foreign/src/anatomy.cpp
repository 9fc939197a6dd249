#include "varen/tools/foreign/anatomy.h"

#include <nlohmann/json.hpp>

namespace varen::tools {
namespace {

double draw(SynthRandom& random, double low, double high) { return random.uniform(low, high); }

}  // namespace

ForeignAnatomy random_foreign_anatomy(SynthRandom& random, const ForeignAnatomyRanges& ranges) {
  const ForeignAnatomy& lo = ranges.min;
  const ForeignAnatomy& hi = ranges.max;
  ForeignAnatomy a;
  // One draw per field in declaration order, so that a horse's anatomy depends on its stream only.
  a.withers_height = draw(random, lo.withers_height, hi.withers_height);
  a.body_length = draw(random, lo.body_length, hi.body_length);
  a.barrel_depth = draw(random, lo.barrel_depth, hi.barrel_depth);
  a.barrel_width = draw(random, lo.barrel_width, hi.barrel_width);
  a.leg_length = draw(random, lo.leg_length, hi.leg_length);
  a.leg_thickness = draw(random, lo.leg_thickness, hi.leg_thickness);
  a.hoof_size = draw(random, lo.hoof_size, hi.hoof_size);
  a.withers = draw(random, lo.withers, hi.withers);
  a.croup = draw(random, lo.croup, hi.croup);
  a.croup_slope_deg = draw(random, lo.croup_slope_deg, hi.croup_slope_deg);
  a.neck_length = draw(random, lo.neck_length, hi.neck_length);
  a.neck_angle_deg = draw(random, lo.neck_angle_deg, hi.neck_angle_deg);
  a.crest = draw(random, lo.crest, hi.crest);
  a.head_length = draw(random, lo.head_length, hi.head_length);
  a.head_depth = draw(random, lo.head_depth, hi.head_depth);
  a.head_angle_deg = draw(random, lo.head_angle_deg, hi.head_angle_deg);
  a.jaw = draw(random, lo.jaw, hi.jaw);
  a.muzzle = draw(random, lo.muzzle, hi.muzzle);
  a.ear_length = draw(random, lo.ear_length, hi.ear_length);
  a.tail_length = draw(random, lo.tail_length, hi.tail_length);
  const int first = static_cast<int>(lo.tail);
  const int count = static_cast<int>(hi.tail) - first + 1;
  a.tail = static_cast<TailCarriage>(first + static_cast<int>(random.below(static_cast<std::uint64_t>(count))));
  a.mane = draw(random, lo.mane, hi.mane);
  return a;
}

std::string tail_carriage_name(TailCarriage carriage) {
  switch (carriage) {
    case TailCarriage::kHanging:
      return "hanging";
    case TailCarriage::kRaised:
      return "raised";
    case TailCarriage::kStreaming:
      return "streaming";
  }
  return "hanging";
}

nlohmann::json anatomy_to_json(const ForeignAnatomy& a) {
  return {{"withers_height_m", a.withers_height},
          {"lengths_are_ratios_of", "withers_height_m"},
          {"body_length", a.body_length},
          {"barrel_depth", a.barrel_depth},
          {"barrel_width_over_depth", a.barrel_width},
          {"leg_length", a.leg_length},
          {"leg_thickness", a.leg_thickness},
          {"hoof_size", a.hoof_size},
          {"withers", a.withers},
          {"croup", a.croup},
          {"croup_slope_deg", a.croup_slope_deg},
          {"neck_length", a.neck_length},
          {"neck_angle_deg", a.neck_angle_deg},
          {"crest", a.crest},
          {"head_length", a.head_length},
          {"head_depth_over_length", a.head_depth},
          {"head_angle_deg", a.head_angle_deg},
          {"jaw", a.jaw},
          {"muzzle", a.muzzle},
          {"ear_length", a.ear_length},
          {"tail_length", a.tail_length},
          {"tail_carriage", tail_carriage_name(a.tail)},
          {"mane", a.mane}};
}

}  // namespace varen::tools
