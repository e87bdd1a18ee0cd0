#pragma once
// Where the two arches meet in a virtual cut of the occluded model: the section polylines
// of the maxillary and of the mandible in one plane, and the places where they come
// within a tolerance of each other (the occlusal contacts an orthodontist reads off a
// cut), with the closest approach when they never do.
#include <vector>

#include "core/geometry/vec.h"
#include "core/mesh/plane_cut.h"

namespace divitor::ortho {

struct SectionContact {
  Vec3 maxillaryPoint, mandiblePoint;  // the closest pair of the contact (mm, the sections' frame)
  double distance = 0;                 // mm between them
  double length = 0;                   // mm along the maxillary section within the tolerance
};

struct SectionContacts {
  std::vector<SectionContact> contacts;  // each run of the maxillary sections within `tolerance`
  // The closest approach of the two sections over the whole plane (also when there is no
  // contact); distance is infinite when either side has no section.
  SectionContact closest;
};

// @pre tolerance >= 0; both section sets from cuts by the same plane.
SectionContacts findSectionContacts(const std::vector<SectionLoop>& maxillary, const std::vector<SectionLoop>& mandible,
                                    double tolerance);

}  // namespace divitor::ortho
