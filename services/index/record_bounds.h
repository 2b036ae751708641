// The value bounds of a record identity, for IndexOptions::value_bounds: the
// index library knows rows, the descriptor library what range each value of
// its records can take (HybridValueBounds, value_bounds.h).
#ifndef RADISH_SERVICES_INDEX_RECORD_BOUNDS_H_
#define RADISH_SERVICES_INDEX_RECORD_BOUNDS_H_

#include <optional>

#include "index/descriptor_record.h"

namespace radish {

// [G | L]'s bounds for hybrid records; nullopt for other kinds (any finite
// value) and unparsable keys.
std::optional<index::ValueBounds> RecordBounds(
    const index::DescriptorIdentity& identity);

}  // namespace radish

#endif  // RADISH_SERVICES_INDEX_RECORD_BOUNDS_H_
