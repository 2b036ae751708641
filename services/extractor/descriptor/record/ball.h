// A ball: the record's mesh facts keep the minimum enclosing ball
// (geometry/min_enclosing_ball.h computes it).
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RECORD_BALL_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RECORD_BALL_H_

#include "services/extractor/descriptor/record/vec3.h"

namespace radish {

struct Ball {
  Vec3 center;
  double radius = 0;
};

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RECORD_BALL_H_
