#include "services/extractor/descriptor/record/descriptor.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"
#include "services/extractor/descriptor/record/cube_cells.h"
#include "services/extractor/descriptor/record/zernike_layout.h"

namespace radish {

namespace {

bool IsKnownAlignment(Alignment a) {
  return a == Alignment::kNone || a == Alignment::kPca || a == Alignment::kCpca;
}

// "none+cpca"; an unknown value prints as its number.
std::string FramesName(const std::vector<Alignment>& frames) {
  return absl::StrJoin(frames, "+", [](std::string* out, Alignment a) {
    if (IsKnownAlignment(a)) {
      absl::StrAppend(out, std::string(AlignmentName(a)));
    } else {
      absl::StrAppend(out, static_cast<int>(a));
    }
  });
}

}  // namespace

std::vector<Alignment> DescriptorParams::FrameAlignments() const {
  if (frames.empty()) return {align};
  return frames;
}

int DescriptorParams::frame_count() const {
  return frames.empty() ? 1 : static_cast<int>(frames.size());
}

int DescriptorParams::frame_global_size() const {
  if (cube_cells > 0) return 6 * cube_cells * cube_cells;
  const int rows = static_cast<int>(std::lround(180.0 / bin_degrees));
  return rows * 2 * rows;
}

int DescriptorParams::frame_local_size() const { return views * kZernikeCount; }

int DescriptorParams::harmonic_size() const {
  return harmonic_shells * harmonic_bands;
}

int DescriptorParams::global_size() const {
  return frame_count() * frame_global_size() + harmonic_size();
}

int DescriptorParams::local_size() const {
  return frame_count() * frame_local_size();
}

bool operator==(const DescriptorParams& a, const DescriptorParams& b) {
  return a.bin_degrees == b.bin_degrees && a.grid == b.grid &&
         a.gray_offset == b.gray_offset && a.image_size == b.image_size &&
         a.align == b.align && a.views == b.views &&
         a.FrameAlignments() == b.FrameAlignments() &&
         a.sqrt_values == b.sqrt_values && a.cube_cells == b.cube_cells &&
         a.harmonic_shells == b.harmonic_shells &&
         (a.harmonic_shells == 0 || (a.harmonic_bands == b.harmonic_bands &&
                                     a.harmonic_scale == b.harmonic_scale)) &&
         a.pose_group == b.pose_group;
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
  if (p.views != 13 && p.views != 26) {
    return absl::InvalidArgumentError(
        absl::StrCat("views is ", p.views,
                     "; it must be 13 (the standard views) or 26 (with their "
                     "opposites)"));
  }
  if (p.cube_cells < 0 || p.cube_cells > kMaxCubeCells) {
    return absl::InvalidArgumentError(
        absl::StrCat("cube_cells is ", p.cube_cells, "; it must be 0 (spec's ",
                     "bins) or 1..", kMaxCubeCells));
  }
  if (p.harmonic_shells < 0 || p.harmonic_shells > 64) {
    return absl::InvalidArgumentError(
        absl::StrCat("harmonic_shells is ", p.harmonic_shells,
                     "; it must be 0 (none) or 1..64"));
  }
  if (p.harmonic_shells > 0 &&
      (p.harmonic_bands < 1 || p.harmonic_bands > 32 ||
       !(p.harmonic_scale > 0 && p.harmonic_scale < 1e6))) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "harmonic_bands is %d and harmonic_scale %g; they must be in 1..32 "
        "and (0, 1e6)",
        p.harmonic_bands, p.harmonic_scale));
  }
  if (p.pose_group != 1 && p.pose_group != 24 && p.pose_group != 48) {
    return absl::InvalidArgumentError(absl::StrCat(
        "pose_group is ", p.pose_group, "; it must be 1, 24 or 48"));
  }
  if (p.pose_group > 1 &&
      (p.views != 26 || p.cube_cells == 0 || p.frame_count() != 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat("pose_group ", p.pose_group,
                     " needs views 26, a cube-map G (cube_cells > 0) and one "
                     "frame, so that every pose permutes the values"));
  }
  if (!IsKnownAlignment(p.align)) {
    return absl::InvalidArgumentError(
        absl::StrCat("align is ", static_cast<int>(p.align),
                     "; it must be none, pca or cpca"));
  }
  if (p.frames.empty()) return absl::OkStatus();
  const std::string frames = FramesName(p.frames);
  if (p.frames.size() > static_cast<size_t>(kMaxFrames)) {
    return absl::InvalidArgumentError(absl::StrCat("frames is ", frames,
                                                   "; it may name at most ",
                                                   kMaxFrames, " alignments"));
  }
  for (size_t i = 0; i < p.frames.size(); ++i) {
    if (!IsKnownAlignment(p.frames[i])) {
      return absl::InvalidArgumentError(
          absl::StrCat("frames is ", frames, "; frame ", i + 1,
                       " is not an alignment (none, pca or cpca)"));
    }
    if (std::find(p.frames.begin(), p.frames.begin() + i, p.frames[i]) !=
        p.frames.begin() + i) {
      return absl::InvalidArgumentError(absl::StrCat(
          "frames is ", frames, "; ", std::string(AlignmentName(p.frames[i])),
          " appears twice (each frame must be distinct)"));
    }
  }
  if (p.frames.front() != p.align) {
    return absl::InvalidArgumentError(
        absl::StrCat("frames is ", frames, " but align is ",
                     std::string(AlignmentName(p.align)),
                     "; the first frame must be the alignment"));
  }
  return absl::OkStatus();
}

std::string ParamsKey(const DescriptorParams& p) {
  // Fields beyond spec's appear only when set, so older keys are unchanged.
  std::string extra;
  if (p.sqrt_values) extra += "values=sqrt,";
  if (p.cube_cells > 0) absl::StrAppend(&extra, "cube=", p.cube_cells, ",");
  if (p.harmonic_shells > 0) {
    absl::StrAppend(&extra,
                    absl::StrFormat("harmonics=%dx%dx%g,", p.harmonic_shells,
                                    p.harmonic_bands, p.harmonic_scale));
  }
  if (p.pose_group > 1) absl::StrAppend(&extra, "poses=", p.pose_group, ",");
  return absl::StrFormat(
      "bin=%g,grid=%d,offset=%g,width=%d,align=%s,%sviews=%d", p.bin_degrees,
      p.grid, p.gray_offset, p.image_size, FramesName(p.FrameAlignments()),
      extra, p.views);
}

absl::StatusOr<DescriptorParams> ParseParamsKey(absl::string_view key) {
  DescriptorParams p;
  auto bad = [&](absl::string_view why) {
    return absl::InvalidArgumentError(
        absl::StrCat("parameter key '", key, "' does not parse: ", why));
  };
  // The six fields spec's key always has, then the optional ones; each at
  // most once, so that a repeated field cannot stand in for a missing one.
  int required = 0;
  std::set<std::string> seen;
  for (absl::string_view field : absl::StrSplit(key, ',')) {
    std::pair<absl::string_view, absl::string_view> kv =
        absl::StrSplit(field, absl::MaxSplits('=', 1));
    const auto& [name, value] = kv;
    if (!seen.insert(std::string(name)).second) {
      return bad(absl::StrCat("'", name, "' appears twice"));
    }
    bool ok = false;
    if (name == "bin") {
      ok = absl::SimpleAtod(value, &p.bin_degrees);
    } else if (name == "grid") {
      ok = absl::SimpleAtoi(value, &p.grid);
    } else if (name == "offset") {
      ok = absl::SimpleAtod(value, &p.gray_offset);
    } else if (name == "width") {
      ok = absl::SimpleAtoi(value, &p.image_size);
    } else if (name == "align") {
      std::vector<Alignment> frames;
      ok = true;
      for (absl::string_view frame : absl::StrSplit(value, '+')) {
        Alignment a = Alignment::kNone;
        ok = ok &&
             ParseAlignment(std::string_view(frame.data(), frame.size()), &a);
        frames.push_back(a);
      }
      if (ok) {
        p.align = frames.front();
        // A single frame stays implicit, as ParamsKey's input had it.
        if (frames.size() > 1) p.frames = std::move(frames);
      }
    } else if (name == "views") {
      ok = absl::SimpleAtoi(value, &p.views);
    } else if (name == "values") {
      if (value != "sqrt") return bad("bad value for 'values'");
      p.sqrt_values = true;
      continue;
    } else if (name == "cube" || name == "poses" || name == "harmonics") {
      if (name == "cube") {
        ok = absl::SimpleAtoi(value, &p.cube_cells);
      } else if (name == "poses") {
        ok = absl::SimpleAtoi(value, &p.pose_group);
      } else {
        std::vector<absl::string_view> parts = absl::StrSplit(value, 'x');
        ok = parts.size() == 3 &&
             absl::SimpleAtoi(parts[0], &p.harmonic_shells) &&
             absl::SimpleAtoi(parts[1], &p.harmonic_bands) &&
             absl::SimpleAtod(parts[2], &p.harmonic_scale);
      }
      if (!ok) return bad(absl::StrCat("bad value for '", name, "'"));
      continue;
    } else {
      return bad(absl::StrCat("unknown field '", name, "'"));
    }
    if (!ok) return bad(absl::StrCat("bad value for '", name, "'"));
    ++required;
  }
  if (required != 6) {
    return bad("it needs bin, grid, offset, width, align, views");
  }
  return p;
}

}  // namespace radish
