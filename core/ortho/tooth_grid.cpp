#include "core/ortho/tooth_grid.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "core/error/error.h"

namespace divitor::ortho {

bool isFdiOfJaw(int fdi, batch::Arch jaw) {
  const int quadrant = fdi / 10, position = fdi % 10;
  const bool permanent = quadrant >= 1 && quadrant <= 4 && position >= 1 && position <= 8;
  const bool deciduous = quadrant >= 5 && quadrant <= 8 && position >= 1 && position <= 5;
  if (!permanent && !deciduous) return false;
  const int q = permanent ? quadrant : quadrant - 4;
  if (jaw == batch::Arch::Maxillary) return q == 1 || q == 2;
  if (jaw == batch::Arch::Mandible) return q == 3 || q == 4;
  return false;
}

int permanentQuadrant(batch::Arch jaw, int side) {
  if (jaw == batch::Arch::Maxillary) return side > 0 ? 2 : 1;
  return side > 0 ? 3 : 4;
}

std::string keyImageWhere(const batch::KeyImage& key) {
  return std::string("<tooth-grid><key-image role=") + batch::archName(key.role) +
         " slice=" + std::to_string(key.slice) + ">";
}

std::string cellWhere(const batch::KeyImage& key, const batch::ToothCell& cell) {
  return keyImageWhere(key) + "<cell fdi=" + std::to_string(cell.fdi) + ">";
}

namespace {

void validateCell(const batch::KeyImage& key, const batch::ToothCell& cell, const Volume& volume) {
  const std::string where = cellWhere(key, cell);
  if (!isFdiOfJaw(cell.fdi, key.role))
    throwBadInput(where, std::string("not an FDI tooth number of the ") + batch::archName(key.role) + " jaw");
  if (!std::isfinite(cell.column) || !std::isfinite(cell.row) || !std::isfinite(cell.width) ||
      !std::isfinite(cell.height) || !(cell.width > 0) || !(cell.height > 0))
    throwBadInput(where, "column, row, width and height must be finite, width and height > 0");
  const double columns = volume.size[0], rows = volume.size[1];
  if (cell.column < 0 || cell.row < 0 || cell.column + cell.width > columns || cell.row + cell.height > rows)
    throwBadInput(where, "cell (column " + std::to_string(cell.column) + ", row " + std::to_string(cell.row) +
                             ", " + std::to_string(cell.width) + " x " + std::to_string(cell.height) +
                             ") lies outside the " + std::to_string(volume.size[0]) + " x " +
                             std::to_string(volume.size[1]) + " image");
}

}  // namespace

void validateToothGrid(const std::vector<batch::KeyImage>& grid, const Volume& volume, batch::Arch jaw) {
  if (jaw != batch::Arch::Maxillary && jaw != batch::Arch::Mandible)
    throwBadInput("<tooth-grid>", "teeth are numbered per arch: the jaw must be maxillary or mandible");
  std::set<int> slices;
  for (const batch::KeyImage& key : grid) {
    const std::string where = keyImageWhere(key);
    if (key.role == batch::Arch::Both)
      throwBadInput(where, "role must be maxillary or mandible (a grid numbers the teeth of one arch)");
    if (key.role != jaw) continue;
    if (key.slice < 0 || key.slice >= volume.size[2])
      throwBadInput(where, "slice out of range: the series has " + std::to_string(volume.size[2]) + " slices (0.." +
                               std::to_string(volume.size[2] - 1) + ")");
    if (!slices.insert(key.slice).second) throwBadInput(where, "two key images on one slice");
    if (key.cells.empty()) throwBadInput(where, "no <cell>");
    std::set<int> numbers;
    for (const batch::ToothCell& cell : key.cells) {
      if (!numbers.insert(cell.fdi).second) throwBadInput(cellWhere(key, cell), "tooth given twice in one key image");
      validateCell(key, cell, volume);
    }
  }
}

std::vector<batch::KeyImage> keyImagesOf(const std::vector<batch::KeyImage>& grid, batch::Arch jaw) {
  std::vector<batch::KeyImage> keys;
  for (const batch::KeyImage& key : grid)
    if (key.role == jaw) keys.push_back(key);
  std::sort(keys.begin(), keys.end(), [](const auto& a, const auto& b) { return a.slice < b.slice; });
  return keys;
}

namespace {

struct KeyCell {
  int slice;
  CellRect rect;
};

CellRect interpolate(const KeyCell& a, const KeyCell& b, int k) {
  const double t = static_cast<double>(k - a.slice) / static_cast<double>(b.slice - a.slice);
  auto mix = [t](double x, double y) { return x + (y - x) * t; };
  return {mix(a.rect.column, b.rect.column), mix(a.rect.row, b.rect.row), mix(a.rect.width, b.rect.width),
          mix(a.rect.height, b.rect.height)};
}

std::vector<CellRect> predictTooth(const std::vector<KeyCell>& keys, int sliceCount) {
  std::vector<CellRect> cells(static_cast<size_t>(sliceCount));
  for (int k = 0; k < sliceCount; ++k) {
    CellRect& cell = cells[static_cast<size_t>(k)];
    if (k <= keys.front().slice) {
      cell = keys.front().rect;
    } else if (k >= keys.back().slice) {
      cell = keys.back().rect;
    } else {
      size_t after = 1;
      while (keys[after].slice < k) ++after;
      cell = interpolate(keys[after - 1], keys[after], k);
    }
  }
  return cells;
}

}  // namespace

std::map<int, std::vector<CellRect>> predictGrid(const std::vector<batch::KeyImage>& keys, int sliceCount) {
  std::map<int, std::vector<KeyCell>> byTooth;
  for (const batch::KeyImage& key : keys)
    for (const batch::ToothCell& c : key.cells)
      byTooth[c.fdi].push_back({key.slice, {c.column, c.row, c.width, c.height}});
  std::map<int, std::vector<CellRect>> grid;
  for (const auto& [fdi, cells] : byTooth) grid[fdi] = predictTooth(cells, sliceCount);
  return grid;
}

}  // namespace divitor::ortho
