#include "core/ortho/occlusion.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/error/error.h"

namespace divitor::ortho {

namespace {

constexpr double kDeg = 180 / std::numbers::pi;

std::string fmt(double v, int decimals = 2) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string vecText(Vec3 v) { return "(" + fmt(v.x, 3) + ", " + fmt(v.y, 3) + ", " + fmt(v.z, 3) + ")"; }

Mat3 fromRows(Vec3 x, Vec3 y, Vec3 z) {
  Mat3 r;
  r.m = {x.x, x.y, x.z, y.x, y.y, y.z, z.x, z.y, z.z};
  return r;
}

}  // namespace

Mat3 occlusionRotation(Vec3 errorVector, const std::string& where) {
  const double length = norm(errorVector);
  if (!(length > 0) || !std::isfinite(length))
    throwBadInput(where, "the mark vector " + vecText(errorVector) + " has no direction");
  const Vec3 z = errorVector / length;
  const Vec3 yw{0, 1, 0}, xw{1, 0, 0};
  Vec3 x, y;
  if (std::fabs(dot(yw, z)) < std::cos(25 / kDeg)) {
    y = normalized(yw - z * dot(yw, z));  // Gram–Schmidt against patient y
    x = cross(y, z);                      // X = Y × Z (Z × Y would be a mirror, det −1)
  } else {
    // V_err almost along patient y: Y_w would leave Y ill-defined; start from patient x.
    x = normalized(xw - z * dot(xw, z));
    y = cross(z, x);
  }
  const Mat3 r = fromRows(x, y, z);
  if (std::fabs(r.determinant() - 1) > 1e-9)
    throwBadInput(where, "internal: the occlusion rotation has determinant " + fmt(r.determinant(), 12));
  return r;
}

double rotationAngleDeg(const Mat3& r) {
  const double c = (r(0, 0) + r(1, 1) + r(2, 2) - 1) / 2;
  return std::acos(std::clamp(c, -1.0, 1.0)) * kDeg;
}

OcclusionCorrection computeOcclusion(const NeedleMark& maxillary, const NeedleMark& mandible, const std::string& where,
                                     const OcclusionOptions& options) {
  if (maxillary.role != batch::Arch::Maxillary || mandible.role != batch::Arch::Mandible)
    throwBadInput(where, std::string("marks swapped: the maxillary argument is a ") + batch::archName(maxillary.role) +
                             " mark and the mandible argument a " + batch::archName(mandible.role) + " mark");
  OcclusionCorrection c;
  c.maxillaryTip = maxillary.tip;
  c.mandibleTip = mandible.tip;
  c.maxillaryTipSlice = maxillary.sliceIndex;
  c.mandibleTipSlice = mandible.sliceIndex;
  c.errorVector = maxillary.tip - mandible.tip;
  c.distZ = c.errorVector.z;
  const double length = norm(c.errorVector);
  if (!(length >= options.minDistanceMm))
    throwBadInput(where, "the mark tips are " + fmt(length) + " mm apart (maxillary " + vecText(maxillary.tip) +
                             ", mandible " + vecText(mandible.tip) + "), less than " + fmt(options.minDistanceMm) +
                             " mm: the casts were not pulled apart, or one needle was found twice");
  // The box lies either way round on the bed: the mark vector runs along +z or -z.
  c.boxTurned = c.errorVector.z < 0;
  const double lean = std::acos(std::clamp(std::fabs(c.errorVector.z) / length, 0.0, 1.0)) * kDeg;
  if (lean > options.maxTiltDeg)
    throwBadInput(where, "implausible marks: the vector from the mandible's tip to the maxillary's " +
                             vecText(c.errorVector) + " leans " + fmt(lean, 1) + " degrees from the bed axis (z), more than " +
                             fmt(options.maxTiltDeg, 0) + ": not a bed slope (a mark of the wrong needle?)");
  c.rotation = occlusionRotation(c.errorVector, where);
  c.maxillary = Transform::fromRotationTranslation(c.rotation, {});
  c.mandible = Transform::fromRotationTranslation(c.rotation, {0, 0, length});
  c.slopeDeg = rotationAngleDeg(c.rotation);
  // The slope of the box's own axis (maxillary side up): the mark vector, reversed when
  // the box is turned.
  const Vec3 u = c.errorVector / length * (c.boxTurned ? -1.0 : 1.0);
  c.tiltXDeg = std::asin(std::clamp(-u.y, -1.0, 1.0)) * kDeg;
  c.tiltYDeg = std::atan2(u.x, u.z) * kDeg;
  return c;
}

Mesh occludedModel(const Mesh& maxillary, const Mesh& mandible, const OcclusionCorrection& correction) {
  Mesh upper = maxillary, lower = mandible;
  transformMesh(upper, correction.maxillary, "occlusion: maxillary");
  transformMesh(lower, correction.mandible, "occlusion: mandible");
  Mesh out;
  out.vertices = std::move(upper.vertices);
  out.triangles = std::move(upper.triangles);
  const uint32_t offset = static_cast<uint32_t>(out.vertices.size());
  out.vertices.insert(out.vertices.end(), lower.vertices.begin(), lower.vertices.end());
  for (const Triangle& t : lower.triangles) out.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  if (upper.hasLabels() && lower.hasLabels()) {
    out.labels = std::move(upper.labels);
    out.labels.insert(out.labels.end(), lower.labels.begin(), lower.labels.end());
  }
  return out;
}

}  // namespace divitor::ortho
