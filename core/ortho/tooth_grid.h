#pragma once
// The numbered tooth grid of one arch: on key images (slices of the
// arch's volume) a rectangular cell per tooth, numbered in FDI ISO 3950 (11–18, 21–28
// upper; 31–38, 41–48 lower; 51–55 … 81–85 deciduous). The grid is set on key images and
// predicted for every other slice of the sequence: interpolated between the key images
// that hold the tooth, held beyond them.
//
// A cell is given in pixels of its slice (batch::ToothCell): it covers the pixels whose
// centres (i = column index, j = row index) satisfy column ≤ i < column + width and
// row ≤ j < row + height.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/batch/arch.h"
#include "core/batch/render_batch.h"
#include "core/image/volume.h"

namespace divitor::ortho {

// FDI numbers: quadrant (tens digit) and position from the midline (units digit).
// True for 11–18, 21–28, 51–55, 61–65 (maxillary) or 31–38, 41–48, 71–75, 81–85 (mandible).
bool isFdiOfJaw(int fdi, batch::Arch jaw);
// The quadrant for a side of the midline: +1 the patient's left (2, 3), -1 the right (1, 4).
int permanentQuadrant(batch::Arch jaw, int side);

// "<tooth-grid><key-image role=maxillary slice=40>" (and "<cell fdi=11>" appended for a cell):
// the WHERE of every grid error.
std::string keyImageWhere(const batch::KeyImage& key);
std::string cellWhere(const batch::KeyImage& key, const batch::ToothCell& cell);

// Checks the key images of `jaw` against the volume: role Maxillary or Mandible, slice in
// [0, slices), no two key images on one slice, at least one cell, FDI numbers of the jaw
// and unique per key image, every cell inside the image (non-empty, finite).
// Key images of the other jaw are ignored (a batch file's grid holds both arches).
// @throws BadInput "<tooth-grid><key-image role=R slice=S>[<cell fdi=N>]: what".
void validateToothGrid(const std::vector<batch::KeyImage>& grid, const Volume& volume, batch::Arch jaw);

// The key images of `jaw`, sorted by slice.
std::vector<batch::KeyImage> keyImagesOf(const std::vector<batch::KeyImage>& grid, batch::Arch jaw);

struct CellRect {
  double column = 0, row = 0, width = 0, height = 0;  // pixels, as batch::ToothCell
  double centreColumn() const { return column + width / 2; }
  double centreRow() const { return row + height / 2; }
  bool contains(int i, int j) const { return i >= column && i < column + width && j >= row && j < row + height; }
  CellRect shifted(double di, double dj) const { return {column + di, row + dj, width, height}; }
};

// The predicted cell of every tooth on every slice [0, sliceCount): a tooth's cell on
// slice k is interpolated linearly between the key images before and after k that hold
// it, and held as on the nearest one beyond them. (Not extrapolated: a pixel of hand
// placement between two close key images would become millimetres twenty slices on; the
// labelling's re-anchoring follows teeth that lean.)
// @pre keys validated, of one jaw, sorted by slice.
std::map<int, std::vector<CellRect>> predictGrid(const std::vector<batch::KeyImage>& keys, int sliceCount);

}  // namespace divitor::ortho
