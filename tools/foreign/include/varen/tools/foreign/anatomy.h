#pragma once
// The anatomy of a foreign horse: a horse made by a path of its own (foreign_body, foreign_skeleton),
// not by the default model's recipe or shape space, so that a benchmark on it measures what the
// model cannot reproduce.
//
// Every length but the withers height is a ratio of the withers height: the body is laid out in
// those ratios and scaled at the end so that the top of the withers stands at `withers_height`.
// Frame of the built horse: x forward, y up, the horse's left at -z, hooves on y = 0 (metres).

#include <nlohmann/json_fwd.hpp>
#include <string>

#include "varen/tools/simulator/synth_random.h"

namespace varen::tools {

// How the tail is carried at rest (gaits may raise it further).
enum class TailCarriage { kHanging, kRaised, kStreaming };

struct ForeignAnatomy {
  double withers_height = 1.5;    // Metres, ground to the top of the withers.
  double body_length = 1.02;      // Point of shoulder to point of buttock.
  double barrel_depth = 0.46;     // Top of the back to the underline of the chest.
  double barrel_width = 0.42;     // Half-width of the barrel over its depth (dimensionless).
  double leg_length = 0.58;       // Ground to the elbow.
  double leg_thickness = 0.026;   // Cannon radius.
  double hoof_size = 0.044;       // Hoof radius at the sole.
  double withers = 0.045;         // How far the withers rise above the back line.
  double croup = 0.0;             // Croup height minus withers height (negative: croup lower).
  double croup_slope_deg = 20.0;  // Slope of the croup towards the tail, degrees below horizontal.
  double neck_length = 0.5;       // Withers-front to the poll.
  double neck_angle_deg = 45.0;   // Neck axis above horizontal, degrees.
  double crest = 0.5;             // 0: straight topline of the neck, 1: a heavy stallion's crest.
  double head_length = 0.42;      // Poll to the front of the muzzle.
  double head_depth = 0.4;        // Depth of the jaw over the head length (dimensionless).
  double head_angle_deg = 40.0;   // Head axis below horizontal, degrees.
  double jaw = 1.0;               // Jowl (cheek) radius relative to the head depth (dimensionless).
  double muzzle = 0.65;           // Muzzle radius relative to the jowl's (dimensionless).
  double ear_length = 0.1;
  double tail_length = 0.55;  // Dock root to the end of the hair.
  TailCarriage tail = TailCarriage::kHanging;
  double mane = 0.03;  // Thickness of the mane above the crest.
};

// Uniform ranges of the random anatomy: [min, max] per field. Defaults span pony-like to
// warmblood-like horses; the withers height stays in 1.3-1.65 m.
struct ForeignAnatomyRanges {
  ForeignAnatomy min{1.30,  0.94,  0.40, 0.34, 0.52, 0.020, 0.036,
                     0.015, -0.04, 8.0,  0.38, 30.0, 0.0,   0.34,
                     0.32,  25.0,  0.8,  0.5,  0.09, 0.40,  TailCarriage::kHanging,
                     0.0};
  ForeignAnatomy max{1.65, 1.12, 0.52, 0.52, 0.64, 0.032, 0.052,
                     0.07, 0.04, 32.0, 0.60, 60.0, 1.0,   0.50,
                     0.48, 60.0, 1.35, 0.85, 0.15, 0.75,  TailCarriage::kStreaming,
                     0.06};
};

// Draws every field uniformly from `ranges` (the tail carriage uniformly among the three).
ForeignAnatomy random_foreign_anatomy(SynthRandom& random, const ForeignAnatomyRanges& ranges = {});

std::string tail_carriage_name(TailCarriage carriage);  // "hanging", "raised", "streaming".

// Every field by name; lengths carry the suffix of their unit ("withers_height_m", "neck_angle_deg").
nlohmann::json anatomy_to_json(const ForeignAnatomy& anatomy);

}  // namespace varen::tools
