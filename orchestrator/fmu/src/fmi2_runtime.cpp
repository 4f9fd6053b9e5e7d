// The FMI 2.0 co-simulation functions of an FMU exported by `busride export-fmu`: a shared
// library that reads its model from resources/model.txt and runs it as a fmu::slave. Every call
// catches what the model throws and answers fmi2Error with a logged message: no exception
// crosses the C interface. States follow FMI 2.0 section 4.2.4: instantiated, initialization
// mode, step complete, terminated, error.
#include <cmath>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "busride/fmu/fmi2_cosimulation.h"
#include "busride/fmu/slave.hpp"

#define BUSRIDE_FMI2_EXPORT extern "C" __attribute__((visibility("default")))

namespace {

using busride::fmu::slave;

enum class mode { instantiated, initialization, step_complete, terminated, error };

const char* name_of(mode m) {
  switch (m) {
    case mode::instantiated:
      return "instantiated";
    case mode::initialization:
      return "initialization mode";
    case mode::step_complete:
      return "step complete";
    case mode::terminated:
      return "terminated";
    case mode::error:
      return "error";
  }
  return "?";
}

struct instance {
  std::string name;
  fmi2CallbackFunctions callbacks{};
  bool logging = false;
  mode m = mode::instantiated;
  std::unique_ptr<slave> model;
  double start_time = 0.0;

  // Errors and warnings always reach the logger (they explain a failed call); the rest only with
  // logging on.
  void log(fmi2Status status, const char* category, const std::string& message) const {
    if (!callbacks.logger || (status < fmi2Warning && !logging)) return;
    std::string escaped;  // the message is a format string to the logger
    for (char c : message) escaped += c == '%' ? std::string("%%") : std::string(1, c);
    callbacks.logger(callbacks.componentEnvironment, name.c_str(), status, category,
                     escaped.c_str());
  }
  fmi2Status fail(const std::string& call, const std::string& why) const {
    log(fmi2Error, "logStatusError", call + ": " + why);
    return fmi2Error;
  }
  // The call is allowed in these states, or answers fmi2Error naming the state.
  bool allowed(const char* call, std::initializer_list<mode> modes) const {
    for (auto m0 : modes)
      if (m0 == m) return true;
    fail(call, std::string("not allowed in state '") + name_of(m) + "'");
    return false;
  }
};

instance* as_instance(fmi2Component c) {
  return static_cast<instance*>(c);
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// "file:///a/b%20c", "file:/a/b" or "file://localhost/a/b" → "/a/b c".
std::string path_of_uri(const std::string& uri) {
  std::string rest;
  if (uri.rfind("file://localhost/", 0) == 0)
    rest = uri.substr(16);
  else if (uri.rfind("file:///", 0) == 0)
    rest = uri.substr(7);
  else if (uri.rfind("file:/", 0) == 0)
    rest = uri.substr(5);
  else
    throw std::runtime_error("fmuResourceLocation '" + uri + "' is not a file: URI");
  std::string path;
  for (std::size_t i = 0; i < rest.size(); ++i) {
    if (rest[i] == '%' && i + 2 < rest.size()) {
      path += static_cast<char>(std::stoi(rest.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      path += rest[i];
    }
  }
  return path;
}

busride::common::time_ns to_ns(double seconds) {
  return static_cast<busride::common::time_ns>(std::llround(seconds * 1e9));
}

// Runs `body` (returning fmi2Status) with every exception turned into fmi2Error. A rejected
// argument (std::invalid_argument) leaves the FMU as it was; anything else puts it in the error
// state, where only fmi2Reset, fmi2SetFMUstate and fmi2FreeInstance help.
template <class F>
fmi2Status guarded(fmi2Component c, const char* call, F&& body) {
  auto* i = as_instance(c);
  if (!i) return fmi2Error;
  try {
    return body(*i);
  } catch (const std::invalid_argument& e) {
    return i->fail(call, e.what());
  } catch (const std::exception& e) {
    i->m = mode::error;
    return i->fail(call, e.what());
  } catch (...) {
    i->m = mode::error;
    return i->fail(call, "an unknown error");
  }
}

fmi2Status no_variables(fmi2Component c, const char* call, size_t nvr, const char* type) {
  return guarded(c, call, [&](instance& i) {
    if (nvr == 0) return fmi2OK;
    return i.fail(call, std::string("this FMU has no ") + type + " variables");
  });
}

}  // namespace

BUSRIDE_FMI2_EXPORT const char* fmi2GetTypesPlatform(void) {
  return "default";
}

BUSRIDE_FMI2_EXPORT const char* fmi2GetVersion(void) {
  return "2.0";
}

BUSRIDE_FMI2_EXPORT fmi2Component fmi2Instantiate(fmi2String instance_name, fmi2Type fmu_type,
                                                  fmi2String guid, fmi2String resource_location,
                                                  const fmi2CallbackFunctions* functions,
                                                  fmi2Boolean, fmi2Boolean logging_on) {
  if (!functions || !instance_name || !*instance_name) return nullptr;
  auto i = std::make_unique<instance>();
  i->name = instance_name;
  i->callbacks = *functions;
  i->logging = logging_on == fmi2True;
  try {
    if (fmu_type != fmi2CoSimulation)
      throw std::runtime_error("this FMU is for co-simulation only (fmi2CoSimulation)");
    if (!resource_location) throw std::runtime_error("no fmuResourceLocation given");
    const auto where = path_of_uri(resource_location) + "/model.txt";
    const auto text = read_file(where);
    const auto expected = busride::fmu::guid_of(text);
    if (!guid || expected != guid)
      throw std::runtime_error(std::string("guid '") + (guid ? guid : "(none)") +
                               "' is not this FMU's (" + expected + ")");
    i->model = std::make_unique<slave>(busride::fmu::read_model_data(text, where));
  } catch (const std::exception& e) {
    i->fail("fmi2Instantiate", e.what());
    return nullptr;
  }
  return i.release();
}

BUSRIDE_FMI2_EXPORT void fmi2FreeInstance(fmi2Component c) {
  delete as_instance(c);
}

BUSRIDE_FMI2_EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean logging_on,
                                                   size_t n, const fmi2String categories[]) {
  return guarded(c, "fmi2SetDebugLogging", [&](instance& i) {
    for (size_t k = 0; k < n; ++k) {
      const std::string cat = categories && categories[k] ? categories[k] : "";
      if (cat != "logStatusError" && cat != "logStatusWarning" && cat != "logAll")
        return i.fail("fmi2SetDebugLogging", "unknown log category '" + cat +
                                                 "' (logStatusError, logStatusWarning, logAll)");
    }
    i.logging = logging_on == fmi2True;
    return fmi2OK;
  });
}

BUSRIDE_FMI2_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean, fmi2Real,
                                                   fmi2Real start_time, fmi2Boolean, fmi2Real) {
  return guarded(c, "fmi2SetupExperiment", [&](instance& i) {
    if (!i.allowed("fmi2SetupExperiment", {mode::instantiated})) return fmi2Error;
    if (!std::isfinite(start_time) || start_time < 0)
      throw std::invalid_argument("startTime must be finite and not negative");
    i.start_time = start_time;
    return fmi2OK;
  });
}

BUSRIDE_FMI2_EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
  return guarded(c, "fmi2EnterInitializationMode", [&](instance& i) {
    if (!i.allowed("fmi2EnterInitializationMode", {mode::instantiated})) return fmi2Error;
    // The outputs at the start time are known from now on (again after each fmi2SetReal).
    i.model->initialize(to_ns(i.start_time));
    i.m = mode::initialization;
    return fmi2OK;
  });
}

BUSRIDE_FMI2_EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
  return guarded(c, "fmi2ExitInitializationMode", [&](instance& i) {
    if (!i.allowed("fmi2ExitInitializationMode", {mode::initialization})) return fmi2Error;
    i.model->initialize(to_ns(i.start_time));
    i.m = mode::step_complete;
    i.log(fmi2OK, "logAll",
          "initialized at t = " + std::to_string(i.start_time) + " s: a busride " +
              i.model->kind() + " FMU of " + std::to_string(i.model->variables().size()) +
              " variables, step " + std::to_string(busride::common::to_seconds(i.model->step())) +
              " s");
    return fmi2OK;
  });
}

BUSRIDE_FMI2_EXPORT fmi2Status fmi2Terminate(fmi2Component c) {
  return guarded(c, "fmi2Terminate", [&](instance& i) {
    if (!i.allowed("fmi2Terminate", {mode::step_complete, mode::initialization})) return fmi2Error;
    i.m = mode::terminated;
    return fmi2OK;
  });
}

BUSRIDE_FMI2_EXPORT fmi2Status fmi2Reset(fmi2Component c) {
  return guarded(c, "fmi2Reset", [&](instance& i) {
    i.model->reset();
    i.start_time = 0.0;
    i.m = mode::instantiated;
    return fmi2OK;
  });
}

BUSRIDE_FMI2_EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[],
                                           size_t nvr, fmi2Real value[]) {
  return guarded(c, "fmi2GetReal", [&](instance& i) {
    if (nvr == 0) return fmi2OK;
    if (!vr || !value) throw std::invalid_argument("null vr or value array");
    const bool outputs_known = i.m != mode::instantiated;
    for (size_t k = 0; k < nvr; ++k) {
      const auto& vars = i.model->variables();
      if (vr[k] < vars.size() && vars[vr[k]].kind == busride::fmu::causality::output &&
          !outputs_known)
        return i.fail("fmi2GetReal",
                      "output '" + vars[vr[k]].name + "' has no value before initialization mode");
      if (i.m == mode::error)
        return i.fail("fmi2GetReal", "the FMU is in the error state: reset it or set a state");
      value[k] = i.model->get(vr[k]);
    }
    return fmi2OK;
  });
}

BUSRIDE_FMI2_EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[],
                                           size_t nvr, const fmi2Real value[]) {
  return guarded(c, "fmi2SetReal", [&](instance& i) {
    if (!i.allowed("fmi2SetReal", {mode::instantiated, mode::initialization, mode::step_complete}))
      return fmi2Error;
    if (nvr == 0) return fmi2OK;
    if (!vr || !value) throw std::invalid_argument("null vr or value array");
    for (size_t k = 0; k < nvr; ++k) i.model->set(vr[k], value[k]);
    return fmi2OK;
  });
}

BUSRIDE_FMI2_EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c,
                                                           const fmi2ValueReference vr[],
                                                           size_t nvr, const fmi2Integer order[],
                                                           const fmi2Real value[]) {
  return guarded(c, "fmi2SetRealInputDerivatives", [&](instance& i) {
    if (!i.allowed("fmi2SetRealInputDerivatives", {mode::initialization, mode::step_complete}))
      return fmi2Error;
    if (nvr == 0) return fmi2OK;
    if (!vr || !order || !value) throw std::invalid_argument("null vr, order or value array");
    for (size_t k = 0; k < nvr; ++k)
      if (order[k] != 1)
        throw std::invalid_argument("order " + std::to_string(order[k]) +
                                    ": this FMU interpolates its inputs to the first order only");
    for (size_t k = 0; k < nvr; ++k) i.model->set_derivative(vr[k], value[k]);
    return fmi2OK;
  });
}

BUSRIDE_FMI2_EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c,
                                                            const fmi2ValueReference[], size_t,
                                                            const fmi2Integer[], fmi2Real[]) {
  return guarded(c, "fmi2GetRealOutputDerivatives", [&](instance& i) {
    return i.fail("fmi2GetRealOutputDerivatives",
                  "this FMU provides no output derivatives (maxOutputDerivativeOrder 0)");
  });
}

BUSRIDE_FMI2_EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean) {
  return guarded(c, "fmi2DoStep", [&](instance& i) {
    if (!i.allowed("fmi2DoStep", {mode::step_complete})) return fmi2Error;
    if (!std::isfinite(t) || !std::isfinite(h) || !(h > 0))
      throw std::invalid_argument("currentCommunicationPoint " + std::to_string(t) +
                                  " s, communicationStepSize " + std::to_string(h) +
                                  " s: the step must be finite and positive");
    // The master's time in floating point, the FMU's in integer ns: a communication point
    // within 1 µs of the FMU's time is its time.
    auto t_ns = to_ns(t);
    if (std::llabs(t_ns - i.model->time()) <= 1000) t_ns = i.model->time();
    const auto h_ns = to_ns(h);
    if (h_ns <= 0) throw std::invalid_argument("communicationStepSize below 1 ns");
    i.model->do_step(t_ns, h_ns);
    if (i.logging) i.log(fmi2OK, "logAll", "stepped to t = " + std::to_string(t + h) + " s");
    return fmi2OK;
  });
}

BUSRIDE_FMI2_EXPORT fmi2Status fmi2CancelStep(fmi2Component c) {
  return guarded(c, "fmi2CancelStep", [&](instance& i) {
    return i.fail("fmi2CancelStep", "this FMU steps synchronously: there is no step to cancel");
  });
}

BUSRIDE_FMI2_EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate* state) {
  return guarded(c, "fmi2GetFMUstate", [&](instance& i) {
    if (!state) throw std::invalid_argument("null FMUstate pointer");
    if (i.m == mode::error) return i.fail("fmi2GetFMUstate", "the FMU is in the error state");
    auto bytes = i.model->save();
    if (*state)
      *static_cast<std::string*>(*state) = std::move(bytes);
    else
      *state = new std::string(std::move(bytes));
    return fmi2OK;
  });
}

BUSRIDE_FMI2_EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
  return guarded(c, "fmi2SetFMUstate", [&](instance& i) {
    if (!state) throw std::invalid_argument("null FMUstate");
    i.model->restore(*static_cast<const std::string*>(state));
    i.m = i.model->initialized() ? mode::step_complete : mode::instantiated;
    return fmi2OK;
  });
}

BUSRIDE_FMI2_EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate* state) {
  return guarded(c, "fmi2FreeFMUstate", [&](instance&) {
    if (state) {
      delete static_cast<std::string*>(*state);
      *state = nullptr;
    }
    return fmi2OK;
  });
}

BUSRIDE_FMI2_EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state,
                                                          size_t* size) {
  return guarded(c, "fmi2SerializedFMUstateSize", [&](instance&) {
    if (!state || !size) throw std::invalid_argument("null FMUstate or size");
    *size = static_cast<const std::string*>(state)->size();
    return fmi2OK;
  });
}

BUSRIDE_FMI2_EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state,
                                                     fmi2Byte serialized[], size_t size) {
  return guarded(c, "fmi2SerializeFMUstate", [&](instance&) {
    if (!state || !serialized) throw std::invalid_argument("null FMUstate or buffer");
    const auto& bytes = *static_cast<const std::string*>(state);
    if (size < bytes.size())
      throw std::invalid_argument("buffer of " + std::to_string(size) + " bytes, the state needs " +
                                  std::to_string(bytes.size()));
    std::memcpy(serialized, bytes.data(), bytes.size());
    return fmi2OK;
  });
}

BUSRIDE_FMI2_EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serialized[],
                                                       size_t size, fmi2FMUstate* state) {
  return guarded(c, "fmi2DeSerializeFMUstate", [&](instance& i) {
    if (!serialized || !state) throw std::invalid_argument("null buffer or FMUstate pointer");
    std::string bytes(serialized, size);
    // Checked now rather than at fmi2SetFMUstate: the bytes must be a state of this model.
    const auto saved = i.model->save();
    i.model->restore(bytes);
    i.model->restore(saved);
    if (*state)
      *static_cast<std::string*>(*state) = std::move(bytes);
    else
      *state = new std::string(std::move(bytes));
    return fmi2OK;
  });
}

BUSRIDE_FMI2_EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c,
                                                            const fmi2ValueReference[], size_t,
                                                            const fmi2ValueReference[], size_t,
                                                            const fmi2Real[], fmi2Real[]) {
  return guarded(c, "fmi2GetDirectionalDerivative", [&](instance& i) {
    return i.fail("fmi2GetDirectionalDerivative",
                  "not provided (providesDirectionalDerivative false)");
  });
}

BUSRIDE_FMI2_EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference[],
                                              size_t nvr, fmi2Integer[]) {
  return no_variables(c, "fmi2GetInteger", nvr, "Integer");
}
BUSRIDE_FMI2_EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference[],
                                              size_t nvr, const fmi2Integer[]) {
  return no_variables(c, "fmi2SetInteger", nvr, "Integer");
}
BUSRIDE_FMI2_EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference[],
                                              size_t nvr, fmi2Boolean[]) {
  return no_variables(c, "fmi2GetBoolean", nvr, "Boolean");
}
BUSRIDE_FMI2_EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference[],
                                              size_t nvr, const fmi2Boolean[]) {
  return no_variables(c, "fmi2SetBoolean", nvr, "Boolean");
}
BUSRIDE_FMI2_EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference[],
                                             size_t nvr, fmi2String[]) {
  return no_variables(c, "fmi2GetString", nvr, "String");
}
BUSRIDE_FMI2_EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference[],
                                             size_t nvr, const fmi2String[]) {
  return no_variables(c, "fmi2SetString", nvr, "String");
}

BUSRIDE_FMI2_EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind, fmi2Status*) {
  return guarded(c, "fmi2GetStatus", [&](instance& i) {
    return i.fail("fmi2GetStatus", "no asynchronous step: fmi2DoStep never returns fmi2Pending");
  });
}
BUSRIDE_FMI2_EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s,
                                                 fmi2Real* value) {
  return guarded(c, "fmi2GetRealStatus", [&](instance& i) {
    if (s != fmi2LastSuccessfulTime || !value)
      return i.fail("fmi2GetRealStatus", "only fmi2LastSuccessfulTime is known");
    *value = busride::common::to_seconds(i.model->time());
    return fmi2OK;
  });
}
BUSRIDE_FMI2_EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind,
                                                    fmi2Integer*) {
  return guarded(c, "fmi2GetIntegerStatus",
                 [&](instance& i) { return i.fail("fmi2GetIntegerStatus", "no Integer status"); });
}
BUSRIDE_FMI2_EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s,
                                                    fmi2Boolean* value) {
  return guarded(c, "fmi2GetBooleanStatus", [&](instance& i) {
    if (s != fmi2Terminated || !value) return i.fail("fmi2GetBooleanStatus", "only fmi2Terminated");
    *value = fmi2False;  // the FMU never asks to stop
    return fmi2OK;
  });
}
BUSRIDE_FMI2_EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind,
                                                   fmi2String*) {
  return guarded(c, "fmi2GetStringStatus",
                 [&](instance& i) { return i.fail("fmi2GetStringStatus", "no String status"); });
}
