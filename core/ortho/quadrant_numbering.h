#pragma once
// Which teeth stand along one quadrant, and which FDI position each holds, from the
// plaster's thickness profile along the arch on one slice. Two things a count from the
// midline gets wrong are decided together here:
//  - crowded teeth overlap, so the neck between them is shallow: whether a local minimum
//    of the profile is a boundary between teeth is weighed against the teeth it makes;
//  - a missing tooth leaves its space (or part of it), and the teeth beyond keep their
//    own sizes: positions are not consecutive counts.
// The quadrant is a sequence of runs of plaster along the arch (separated by gaps) with
// candidate necks inside; a choice of necks cuts the runs into teeth, each given a
// position 1..8 (8: third molar) increasing away from the midline. Dynamic programming
// finds the choice of least cost, a sum of squared z-scores:
//   width  a tooth's extent along the arch against the typical mesiodistal width of its
//          position (published tooth-size tables; σ = widthSigmaMm), and its greatest width
//          across the arch against the position's typical vestibulolingual width (σ =
//          acrossSigmaMm; only where it is narrower: a slice high on a crown cuts it short);
//   space  the gap before a tooth (from the midline or the tooth before) against the widths
//          of the positions skipped (σ grows with the space expected: spaces close in part),
//          plus skipCost per skipped position (a missing tooth is the rarer case);
//          The typical widths are scaled by sizeScale: one dentition's teeth are large or
//          small together (the caller weighs the scale of both quadrants against its prior);
//   prior  thirdMolarCost for position 8 (third molars are mostly not erupted on the casts
//          of orthodontic patients);
//   neck   a neck of depth ratio r (its thickness over the lower of the peaks beside it)
//          costs (r / cutSigma)² when cut and ((1 − r) / keepSigma)² when kept inside a tooth.
// O(m² · 8²) for m runs' ends and necks.
#include <utility>
#include <vector>

#include "core/batch/render_batch.h"

namespace divitor::ortho {

struct ProfileNeck {
  double atMm = 0;  // distance from the midline along the arch
  double ratio = 0; // thickness at the neck over the lower peak beside it (0..1)
};

struct ProfileRun {
  double nearMm = 0, farMm = 0;     // extent along the arch from the midline
  std::vector<ProfileNeck> necks;   // inside the run, ordered by atMm
  // The plaster's width across the arch (at, width), ordered by at (a tooth's greatest
  // width across is its vestibulolingual size on a slice through its crown).
  std::vector<std::pair<double, double>> across;
};

struct QuadrantTooth {
  double nearMm = 0, farMm = 0;
  int position = 0;  // 1..8
};

struct QuadrantNumberingOptions {
  double widthSigmaMm = 1.3;
  double acrossSigmaMm = 1.3;
  double spaceSigmaMm = 1.2;      // for a gap where no tooth is missing
  double spaceSigmaShare = 0.2;   // ... plus this share of the space expected
  double skipCost = 2.0;
  double thirdMolarCost = 3.0;
  double cutSigma = 0.55;
  double keepSigma = 0.3;
  double sizeScale = 1.0;         // the typical widths (mesiodistal, vestibulolingual, spaces) times this
};

// Typical mesiodistal and vestibulolingual crown widths of position 1..8 (8: third molar) in the jaw, mm.
double typicalMesiodistalMm(batch::Arch jaw, int position);
double typicalVestibulolingualMm(batch::Arch jaw, int position);

// @pre runs ordered by nearMm, not overlapping, each farMm > nearMm and its necks inside it;
//      jaw Maxillary or Mandible.
struct QuadrantNumbering {
  std::vector<QuadrantTooth> teeth;  // ordered from the midline; empty: cannot be cut into at most 8 teeth
  double cost = 0;                   // of the choice (infinite when empty)
};

QuadrantNumbering numberQuadrant(const std::vector<ProfileRun>& runs, batch::Arch jaw,
                                 const QuadrantNumberingOptions& options = {});

}  // namespace divitor::ortho
