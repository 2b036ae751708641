#include "services/extractor/descriptor/record/cube_cells.h"

#include <algorithm>
#include <cmath>

namespace radish {
namespace {

// floor((t + 1) / 2 * cells) for t in [-1, 1], t = 1 in the last cell.
int CellIndex(double t, int cells) {
  const int i = static_cast<int>(std::floor((t + 1) * 0.5 * cells));
  return std::clamp(i, 0, cells - 1);
}

bool IsSignedPermutation(const Mat3& r) {
  bool column_used[3] = {false, false, false};
  for (int i = 0; i < 3; ++i) {
    int nonzero = 0;
    for (int j = 0; j < 3; ++j) {
      const double v = r.m[i][j];
      if (v == 1 || v == -1) {
        // One +-1 per column too, or two rows collapse onto one axis.
        if (column_used[j]) return false;
        column_used[j] = true;
        ++nonzero;
      } else if (v != 0) {
        return false;
      }
    }
    if (nonzero != 1) return false;
  }
  return true;
}

}  // namespace

int CubeCellOf(const Vec3& u, int cells) {
  int a = 0;
  for (int i = 1; i < 3; ++i) {
    if (std::abs(u[i]) > std::abs(u[a])) a = i;
  }
  const double major = std::abs(u[a]);
  if (!(major > 0)) return 0;
  const int b = a == 0 ? 1 : 0;  // the lower other axis
  const int c = a == 2 ? 1 : 2;  // the higher other axis
  const int face = 2 * a + (u[a] < 0 ? 1 : 0);
  return (face * cells + CellIndex(u[b] / major, cells)) * cells +
         CellIndex(u[c] / major, cells);
}

std::vector<int> CubeCellPermutation(const Mat3& pose, int cells) {
  if (cells < 1 || cells > kMaxCubeCells || !IsSignedPermutation(pose)) {
    return {};
  }
  // A cell's centre direction d: R * mesh seen along d is mesh seen along
  // R^T d, whose cell is the source. Centres are never on a boundary.
  std::vector<int> out(6 * cells * cells);
  for (int face = 0; face < 6; ++face) {
    const int a = face / 2;
    const int b = a == 0 ? 1 : 0;
    const int c = a == 2 ? 1 : 2;
    for (int i = 0; i < cells; ++i) {
      for (int j = 0; j < cells; ++j) {
        Vec3 d;
        d[a] = face % 2 == 0 ? 1 : -1;
        d[b] = (2.0 * i + 1) / cells - 1;
        d[c] = (2.0 * j + 1) / cells - 1;
        Vec3 source;
        for (int k = 0; k < 3; ++k) {
          source[k] =
              pose.m[0][k] * d.x + pose.m[1][k] * d.y + pose.m[2][k] * d.z;
        }
        out[(face * cells + i) * cells + j] = CubeCellOf(source, cells);
      }
    }
  }
  return out;
}

}  // namespace radish
