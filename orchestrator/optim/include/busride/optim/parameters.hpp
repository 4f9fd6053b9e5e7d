#pragma once
// Design parameters by path (issue 28): `occupant.links[seat].stiffness_n_per_m`,
// `vehicle.elements[susp_front_*].damping_n_s_per_m`, ... name a number in a config message and
// are set through protobuf reflection, so every scalar field of the vehicle, seat layout,
// occupant and road messages is reachable without code per field.
//
// A path is ROOT(.FIELD([SELECTOR])?)+ with ROOT one of vehicle, seat_layout, occupant, road.
// A selector picks elements of a repeated message field: an occupant link by its `mass`, any
// other element by its `name` (or by index when the element has neither); `*` and `?` are glob
// patterns and a pattern moves every element it matches together.
#include <google/protobuf/message.h>

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "busride/farm/study.hpp"
#include "occupant.pb.h"
#include "seat_layout.pb.h"
#include "vehicle.pb.h"

namespace busride::orchestration {

enum class config_root { vehicle, seat_layout, occupant, road };
std::string to_string(config_root r);

struct path_segment {
  std::string field;
  std::string selector;  // empty: no [..]
  bool has_selector = false;
};

struct parameter_path {
  std::string text;  // as written
  config_root root = config_root::vehicle;
  std::vector<path_segment> segments;
};

// Parses the syntax only; throws common::input_error naming `where`.
parameter_path parse_parameter_path(const std::string& text, const std::string& where);

// Every numeric field `path` names in `message` (empty when nothing matches). Throws
// common::input_error naming `where` and the closest valid paths when a field does not exist,
// is not a number, or a selector matches nothing.
std::vector<std::pair<google::protobuf::Message*, const google::protobuf::FieldDescriptor*>>
resolve_fields(google::protobuf::Message& message, const parameter_path& path,
               const std::string& where);
void set_parameter(google::protobuf::Message& message, const parameter_path& path, double value,
                   const std::string& where);
// The value of the first field the path names.
double get_parameter(google::protobuf::Message& message, const parameter_path& path,
                     const std::string& where);

// Every concrete numeric path of `message` under `root` (selectors as element names).
std::vector<std::string> valid_paths(const google::protobuf::Message& message,
                                     const std::string& root);
// The `count` entries of `candidates` nearest `text` (edit distance), nearest first.
std::vector<std::string> closest(const std::string& text,
                                 const std::vector<std::string>& candidates, std::size_t count = 3);

// A parameter with its bounds: `PATH=LO:HI`.
struct design_parameter {
  parameter_path path;
  double lo = 0, hi = 0;
};
design_parameter parse_design_parameter(const std::string& spec, const std::string& where);

// The configs a study's scenarios use, each loaded once, and the parameters applied to copies of
// them. Construction checks every path against every config it touches and each bound against
// the model's own validation (a negative stiffness is refused there), so a bad design fails before
// anything runs.
class design_space {
 public:
  design_space(const study& st, std::vector<design_parameter> parameters);

  const std::vector<design_parameter>& parameters() const { return parameters_; }
  std::size_t size() const { return parameters_.size(); }
  // The parameters' values in the study as shipped (first match of each path).
  const std::vector<double>& start() const { return start_; }

  // Writes the configs changed by `x` into `dir` as complete text protos (vehicle.textproto,
  // occupant.textproto, seat_layout.textproto; a suffix -N when the study uses several) and
  // returns the study with its scenarios pointing at them (absolute paths).
  study materialise(const std::vector<double>& x, const std::filesystem::path& dir) const;
  // The same, for a user: also writes dir/study.textproto, a study whose sweeps and scenarios
  // name the written files relative to dir (so `busride sweep dir/study.textproto` runs it).
  void write_configs(const std::vector<double>& x, const std::filesystem::path& dir) const;

  // The vehicle `x` gives for the first scenario (modes.body_max_hz).
  config::Vehicle vehicle_at(const std::vector<double>& x) const;
  std::string vehicle_source() const;

 private:
  struct loaded {
    std::string reference;  // as the scenario names it
    std::filesystem::path path;
    std::unique_ptr<google::protobuf::Message> message;
  };
  const loaded& find(config_root root, const std::string& reference) const;
  std::unique_ptr<google::protobuf::Message> apply(const loaded& l, config_root root,
                                                   const std::vector<double>& x) const;

  study study_;
  std::vector<design_parameter> parameters_;
  std::vector<double> start_;
  std::map<config_root, std::vector<loaded>> configs_;
};

}  // namespace busride::orchestration
