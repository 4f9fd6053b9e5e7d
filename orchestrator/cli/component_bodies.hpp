#pragma once
// The body of a component of each kind (cli/component_bodies.cpp).
#include "busride/component/component_host.hpp"

namespace busride::cli {

// `o.kind`: road | vehicle | occupant | evaluator, stages co-located in one host joined by '+'
// (in chain order), sensor or sink. Throws common::input_error for an unknown kind.
component::component_body component_body_of(const component::component_options& o);

}  // namespace busride::cli
