#pragma once
// A small FMI 2.0 co-simulation master for the tests: unpacks an FMU with libzip, reads its
// modelDescription.xml with tinyxml2 and calls its library through dlopen and the FMI 2.0 C
// functions. Not busride's importer (services/occupant/src/fmu_model.cpp).
#include <dlfcn.h>
#include <tinyxml2.h>
#include <zip.h>

#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "busride/fmu/fmi2_cosimulation.h"

namespace master {
namespace fs = std::filesystem;

inline void unzip(const fs::path& archive, const fs::path& into) {
  int err = 0;
  zip_t* z = zip_open(archive.c_str(), ZIP_RDONLY, &err);
  if (!z) throw std::runtime_error("cannot open " + archive.string());
  for (zip_int64_t i = 0; i < zip_get_num_entries(z, 0); ++i) {
    const std::string name = zip_get_name(z, static_cast<zip_uint64_t>(i), 0);
    if (name.ends_with("/")) {
      fs::create_directories(into / name);
      continue;
    }
    fs::create_directories((into / name).parent_path());
    zip_file_t* f = zip_fopen_index(z, static_cast<zip_uint64_t>(i), 0);
    std::ofstream os(into / name, std::ios::binary);
    char buf[65536];
    for (zip_int64_t got; (got = zip_fread(f, buf, sizeof buf)) > 0;) os.write(buf, got);
    zip_fclose(f);
  }
  zip_close(z);
}

struct variable {
  unsigned vr = 0;
  std::string causality, variability, initial;
};

// One unpacked FMU with its library loaded.
struct fmu {
  fs::path dir;
  tinyxml2::XMLDocument description;
  std::string guid, identifier;
  std::map<std::string, variable> variables;
  std::vector<std::string> names;  // in ModelVariables order
  void* library = nullptr;

  template <class F>
  F* fn(const char* name) const {
    auto* f = reinterpret_cast<F*>(::dlsym(library, name));
    if (!f) throw std::runtime_error(std::string("the FMU lacks ") + name);
    return f;
  }

  fmu(const fs::path& file, const fs::path& scratch) : dir(scratch) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    unzip(file, dir);
    if (description.LoadFile((dir / "modelDescription.xml").c_str()) != tinyxml2::XML_SUCCESS)
      throw std::runtime_error("no modelDescription.xml in " + file.string());
    const auto* root = description.FirstChildElement("fmiModelDescription");
    guid = root->Attribute("guid");
    identifier = root->FirstChildElement("CoSimulation")->Attribute("modelIdentifier");
    for (const auto* sv =
             root->FirstChildElement("ModelVariables")->FirstChildElement("ScalarVariable");
         sv; sv = sv->NextSiblingElement("ScalarVariable")) {
      variable v;
      v.vr = sv->UnsignedAttribute("valueReference");
      v.causality = sv->Attribute("causality") ? sv->Attribute("causality") : "local";
      v.variability = sv->Attribute("variability") ? sv->Attribute("variability") : "continuous";
      v.initial = sv->Attribute("initial") ? sv->Attribute("initial") : "";
      names.push_back(sv->Attribute("name"));
      variables[names.back()] = v;
    }
    const auto lib = dir / "binaries" / "linux64" / (identifier + ".so");
    library = ::dlopen(lib.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!library) throw std::runtime_error(std::string("dlopen: ") + ::dlerror());
  }
  ~fmu() {
    if (library) ::dlclose(library);
  }
  unsigned vr(const std::string& name) const {
    const auto it = variables.find(name);
    if (it == variables.end()) throw std::runtime_error("no variable " + name);
    return it->second.vr;
  }
  std::vector<std::string> with_causality(const std::string& c) const {
    std::vector<std::string> out;
    for (const auto& n : names)
      if (variables.at(n).causality == c) out.push_back(n);
    return out;
  }
};

// One instance; its logger keeps every message.
struct instance {
  const fmu& f;
  fmi2Component c = nullptr;
  fmi2CallbackFunctions callbacks{};
  std::vector<std::string> log;

  static void logger(fmi2ComponentEnvironment env, fmi2String, fmi2Status, fmi2String,
                     fmi2String message, ...) {
    char text[2048];
    va_list args;
    va_start(args, message);
    std::vsnprintf(text, sizeof text, message, args);
    va_end(args);
    static_cast<instance*>(env)->log.push_back(text);
  }

  explicit instance(const fmu& lib, const std::string& name = "test", const char* guid = nullptr)
      : f(lib) {
    callbacks.logger = &instance::logger;
    callbacks.allocateMemory = std::calloc;
    callbacks.freeMemory = std::free;
    callbacks.componentEnvironment = this;
    const std::string resources = "file://" + (f.dir / "resources").string();
    c = f.fn<fmi2InstantiateTYPE>("fmi2Instantiate")(
        name.c_str(), fmi2CoSimulation, guid ? guid : f.guid.c_str(), resources.c_str(), &callbacks,
        fmi2False, fmi2False);
  }
  ~instance() {
    if (c) f.fn<fmi2FreeInstanceTYPE>("fmi2FreeInstance")(c);
  }
  instance(const instance&) = delete;

  fmi2Status setup(double start = 0.0) {
    return f.fn<fmi2SetupExperimentTYPE>("fmi2SetupExperiment")(c, fmi2False, 0, start, fmi2False,
                                                                0);
  }
  fmi2Status enter() {
    return f.fn<fmi2EnterInitializationModeTYPE>("fmi2EnterInitializationMode")(c);
  }
  fmi2Status exit() {
    return f.fn<fmi2ExitInitializationModeTYPE>("fmi2ExitInitializationMode")(c);
  }
  void initialize() {
    if (setup() != fmi2OK || enter() != fmi2OK || exit() != fmi2OK)
      throw std::runtime_error("initialization failed");
  }
  fmi2Status set(const std::vector<unsigned>& vrs, const std::vector<double>& v) {
    return f.fn<fmi2SetRealTYPE>("fmi2SetReal")(c, vrs.data(), vrs.size(), v.data());
  }
  fmi2Status set_derivatives(const std::vector<unsigned>& vrs, const std::vector<double>& dv) {
    const std::vector<fmi2Integer> order(vrs.size(), 1);
    return f.fn<fmi2SetRealInputDerivativesTYPE>("fmi2SetRealInputDerivatives")(
        c, vrs.data(), vrs.size(), order.data(), dv.data());
  }
  std::vector<double> get(const std::vector<unsigned>& vrs) {
    std::vector<double> v(vrs.size());
    if (f.fn<fmi2GetRealTYPE>("fmi2GetReal")(c, vrs.data(), vrs.size(), v.data()) != fmi2OK)
      throw std::runtime_error("fmi2GetReal failed");
    return v;
  }
  fmi2Status step(double t, double h) {
    return f.fn<fmi2DoStepTYPE>("fmi2DoStep")(c, t, h, fmi2True);
  }
};

inline std::vector<unsigned> vrs_of(const fmu& f, const std::vector<std::string>& names) {
  std::vector<unsigned> out;
  for (const auto& n : names) out.push_back(f.vr(n));
  return out;
}

}  // namespace master
