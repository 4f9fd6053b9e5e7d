#pragma once
// Lumped vertical seat-occupant model built from data (configs/schema/occupant.proto): masses
// and spring-damper links; M, C and K are assembled link by link (K += k·g·gᵀ), so they are
// symmetric by construction and a new model is a new file.
#include <string>
#include <vector>

#include "busride/occupant/occupant_model.hpp"

namespace busride::config {
class lumped_occupant_model;
}

namespace busride::occupant {

class lumped_model final : public occupant_model {
 public:
  // Validates `spec`; errors throw common::input_error at `source_name`:line:column naming the
  // field (e.g. "masses[2].mass_kg"). `text` is the file content used to find line numbers
  // (may be empty when the spec did not come from text).
  lumped_model(const config::lumped_occupant_model& spec, const std::string& source_name,
               const std::string& text = {});

  static lumped_model from_file(const std::filesystem::path& path);

  const std::string& name() const override { return name_; }
  const std::vector<std::string>& point_names() const override { return point_names_; }
  const linear::second_order_system& absolute_system() const override { return absolute_; }
  const linear::second_order_system& relative_system() const override { return relative_; }
  // Throws common::input_error when the model has a rigid mass (rigid_mass_kg > 0): its seat
  // force needs the floor acceleration, which the displacement input does not carry.
  const linear::output_map& absolute_outputs() const override;
  const linear::output_map& relative_outputs() const override { return relative_outputs_; }

  // Mass (DOF) index each point reads.
  const std::vector<int>& point_dofs() const { return point_dofs_; }
  // A body on a rigid seat: floor links end on the seat surface; there is no "seat" point.
  bool rigid_seat() const { return rigid_seat_; }
  // Mass moving rigidly with the seat surface (not a DOF); 0 unless the file sets it.
  double rigid_mass_kg() const { return rigid_mass_kg_; }
  std::optional<seat_travel_stop> seat_travel() const override { return travel_; }

 private:
  std::string name_;
  std::vector<std::string> point_names_;
  std::vector<int> point_dofs_;
  bool rigid_seat_ = false;
  double rigid_mass_kg_ = 0.0;
  std::optional<seat_travel_stop> travel_;
  linear::second_order_system absolute_, relative_;
  linear::output_map absolute_outputs_, relative_outputs_;
};

}  // namespace busride::occupant
