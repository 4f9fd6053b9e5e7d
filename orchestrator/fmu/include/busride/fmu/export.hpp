#pragma once
// `busride export-fmu`: a scenario's road, vehicle, occupant or whole chain as an FMI 2.0
// co-simulation FMU. The models are resolved here, where the configuration readers are
// (protobuf): the FMU carries their matrices and the road's samples (resources/model.txt), its
// description (modelDescription.xml) and the runtime library (binaries/linux64/<id>.so).
#include <cstdint>
#include <filesystem>
#include <string>

#include "busride/fmu/model_data.hpp"
#include "busride/scenario/scenario.hpp"

namespace busride::fmu {

// "road", "vehicle", "occupant" or "chain"; throws common::input_error naming the kind.
const std::string& check_kind(const std::string& kind);

// The FMU's model data for `kind` of scenario `s`. Throws common::input_error for a scenario the
// FMU cannot carry (an occupant model that is itself an FMU).
model_data resolve(const common::scenario& s, const std::string& kind);

// modelDescription.xml for model data `d` (whose file text is `model_text`, for the guid).
std::string model_description(const model_data& d, const std::string& model_text,
                              const std::string& identifier);

// The runtime library the FMUs carry: $BUSRIDE_FMU_RUNTIME, the installed one beside the
// executable (<prefix>/lib/busride/busride_fmu.so), or the build tree's.
std::filesystem::path runtime_library();

struct export_summary {
  std::string identifier;
  std::size_t variables = 0, inputs = 0, outputs = 0;
  std::uintmax_t bytes = 0;
};
// Writes the FMU to `out` (through out.partial, renamed when complete).
export_summary export_fmu(const common::scenario& s, const std::string& kind,
                          const std::filesystem::path& out);

}  // namespace busride::fmu
