// Conversions between radish.v1 messages and the descriptor library's types.
#ifndef RADISH_SERVICES_COMMON_DESCRIPTOR_CONVERT_H_
#define RADISH_SERVICES_COMMON_DESCRIPTOR_CONVERT_H_

#include "absl/status/statusor.h"
#include "radish/v1/descriptor.pb.h"
#include "services/extractor/descriptor/record/descriptor.h"

namespace radish {

// Fields left unset (UNSPECIFIED, frames empty) take `defaults`; a field
// set is that value, 0 included. The result is
// validated (InvalidArgumentError naming the field). frames without align
// take align from frames[0]; align without frames is that single frame.
absl::StatusOr<DescriptorParams> ParamsFromProto(
    const v1::DescriptorParams& proto, const DescriptorParams& defaults = {});
void ParamsToProto(const DescriptorParams& params, v1::DescriptorParams* proto);

// A record with a params_key (a kind other than the hybrid) travels as
// params_key with params.align alone.
void DescriptorToProto(const Descriptor& d, v1::Descriptor* proto);
// InvalidArgumentError when the vector lengths do not match the parameters.
// With params_key set (another kind) the vectors are taken as they are and
// only params.align is read; params_key on a radish-rd record is refused.
absl::StatusOr<Descriptor> DescriptorFromProto(const v1::Descriptor& proto);

}  // namespace radish

#endif  // RADISH_SERVICES_COMMON_DESCRIPTOR_CONVERT_H_
