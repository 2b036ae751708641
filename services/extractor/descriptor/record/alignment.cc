#include "services/extractor/descriptor/record/alignment.h"

namespace radish {

std::string_view AlignmentName(Alignment a) {
  switch (a) {
    case Alignment::kNone:
      return "none";
    case Alignment::kPca:
      return "pca";
    case Alignment::kCpca:
      return "cpca";
  }
  return "none";
}

bool ParseAlignment(std::string_view name, Alignment* out) {
  for (Alignment a : {Alignment::kNone, Alignment::kPca, Alignment::kCpca}) {
    if (name == AlignmentName(a)) {
      *out = a;
      return true;
    }
  }
  return false;
}

}  // namespace radish
