#include "services/extractor/descriptor/descriptor.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "services/extractor/descriptor/moments/zernike.h"

namespace radish {

int DescriptorParams::global_size() const {
  const int rows = static_cast<int>(std::lround(180.0 / bin_degrees));
  return rows * 2 * rows;
}

int DescriptorParams::local_size() const { return views * kZernikeCount; }

bool operator==(const DescriptorParams& a, const DescriptorParams& b) {
  return a.bin_degrees == b.bin_degrees && a.grid == b.grid &&
         a.gray_offset == b.gray_offset && a.image_size == b.image_size &&
         a.align == b.align && a.views == b.views;
}

absl::Status ValidateParams(const DescriptorParams& p) {
  if (!(p.bin_degrees >= 1 && p.bin_degrees <= 90)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "bin_degrees is %g; it must be in [1, 90] and divide 180",
        p.bin_degrees));
  }
  const double rows = 180.0 / p.bin_degrees;
  if (std::abs(rows - std::round(rows)) > 1e-9) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "bin_degrees is %g; it must divide 180 (e.g. 15, 30, 45)",
        p.bin_degrees));
  }
  if (p.grid < 1 || p.grid > 16) {
    return absl::InvalidArgumentError(
        absl::StrCat("grid is ", p.grid, "; it must be in [1, 16]"));
  }
  if (!(p.gray_offset >= 0 && p.gray_offset < 1)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "gray_offset is %g; it must be in [0, 1)", p.gray_offset));
  }
  if (p.image_size < 16 || p.image_size > 2048) {
    return absl::InvalidArgumentError(absl::StrCat(
        "image_size is ", p.image_size, "; it must be in [16, 2048]"));
  }
  if (p.views != 13) {
    return absl::InvalidArgumentError(absl::StrCat(
        "views is ", p.views, "; only the standard 13-view set is defined"));
  }
  return absl::OkStatus();
}

std::string ParamsKey(const DescriptorParams& p) {
  return absl::StrFormat("bin=%g,grid=%d,offset=%g,width=%d,align=%s,views=%d",
                         p.bin_degrees, p.grid, p.gray_offset, p.image_size,
                         AlignmentName(p.align), p.views);
}

}  // namespace radish
