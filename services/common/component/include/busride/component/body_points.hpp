#pragma once
// The body points a BodyResponse sample carries ("seat", "pelvis", "chest", "head"), addressed by
// the point names of an occupant model, for the occupant (writer) and evaluator (reader) sides.
#include <string>
#include <vector>

#include "busride/dds/topics.hpp"

namespace busride::component {

// Throws common::input_error for a point without a field in BodyResponse.
double& body_point(dds::body_response& r, const std::string& point);
double body_point(const dds::body_response& r, const std::string& point);
// Throws common::input_error naming `where` for the first point BodyResponse cannot carry.
void check_body_points(const std::vector<std::string>& points, const std::string& where);

}  // namespace busride::component
