// Finding model files (explicit path, the program's folders, the installed prefix) and
// registering the learned generator.

#include <dlfcn.h>

#include <system_error>

#include <obspace/learned/nn.hpp>
#include <obspace/obstacle_space/error.hpp>

#ifndef OBSPACE_INSTALL_MODEL_DIR
#error "OBSPACE_INSTALL_MODEL_DIR must be defined by the build"
#endif

namespace obspace {
namespace {

// The file that holds this code: the shared library, or the executable it is linked into.
std::filesystem::path codeLocation() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&findModel), &info) == 0 || info.dli_fname == nullptr)
    return {};
  std::error_code ec;
  std::filesystem::path p = std::filesystem::canonical(info.dli_fname, ec);
  return ec ? std::filesystem::path{} : p;
}

void addUnique(std::vector<std::filesystem::path>& out, const std::filesystem::path& p) {
  if (p.empty())
    return;
  for (const auto& q : out) {
    if (q == p)
      return;
  }
  out.push_back(p);
}

// "a,b,c" -> {a, b, c}; "" -> {}. An empty item stays (loadFor refuses it by name).
std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> out;
  if (text.empty())
    return out;
  std::size_t begin = 0;
  for (std::size_t comma; (comma = text.find(',', begin)) != std::string::npos; begin = comma + 1)
    out.push_back(text.substr(begin, comma - begin));
  out.push_back(text.substr(begin));
  return out;
}

}  // namespace

std::string shippedModelName(const std::string& family, const std::string& protocol) {
  return family + "_" + protocol + ".obsnn";
}

std::vector<std::filesystem::path> modelSearchPath(
    const std::vector<std::filesystem::path>& first) {
  std::vector<std::filesystem::path> out;
  for (const std::filesystem::path& dir : first)
    addUnique(out, dir);
  // <prefix>/lib/libobspace_learned.so or <prefix>/bin/obspace: <prefix>/share/obspace/models
  // (the build tree's too: build/lib and build/bin).
  if (const std::filesystem::path code = codeLocation(); !code.empty())
    addUnique(out, code.parent_path().parent_path() / "share" / "obspace" / "models");
  addUnique(out, OBSPACE_INSTALL_MODEL_DIR);
  return out;
}

std::filesystem::path findModel(const std::string& name,
                                const std::vector<std::filesystem::path>& first) {
  if (name.empty())
    throw InvalidInput("nn: empty model name");
  const std::filesystem::path given(name);
  const bool explicit_path = name.find('/') != std::string::npos;
  std::error_code ec;
  if (explicit_path || std::filesystem::is_regular_file(given, ec)) {
    if (!std::filesystem::is_regular_file(given, ec))
      throw MissingFile(name + ": model file not found");
    return given;
  }
  std::string looked;
  for (const std::filesystem::path& dir : modelSearchPath(first)) {
    const std::filesystem::path candidate = dir / given;
    if (std::filesystem::is_regular_file(candidate, ec))
      return candidate;
    looked += (looked.empty() ? "" : ", ") + dir.string();
  }
  throw MissingFile("model '" + name + "' not found; looked in: " + looked +
                    " (pass the file's path; obspace's programs also look in OBSPACE_MODEL_DIR)");
}

std::filesystem::path shippedModelPath(const std::string& family, const std::string& protocol,
                                       const std::vector<std::filesystem::path>& first) {
  return findModel(shippedModelName(family, protocol), first);
}

std::vector<ShippedModel> shippedModels(const std::vector<std::string>& families,
                                        const std::vector<std::filesystem::path>& first) {
  std::vector<ShippedModel> out;
  for (const std::string& family : families) {
    for (const char* protocol : {"paper", "family"}) {
      ShippedModel m;
      m.name = shippedModelName(family, protocol);
      try {
        m.path = shippedModelPath(family, protocol, first);
      } catch (const MissingFile&) {
        out.push_back(std::move(m));
        continue;
      }
      try {
        NnOptions o;
        o.model = m.path.string();
        m.identity = NnGenerator(o).identity();
      } catch (const InvalidInput& e) {
        m.error = e.what();
      }
      out.push_back(std::move(m));
    }
  }
  return out;
}

void registerLearnedGenerators(GeneratorRegistry& registry,
                               std::vector<std::filesystem::path> model_dirs) {
  registry.add(
      "nn", "learned transformer generator (paper method), from a model file",
      {{"model", "", "model file or name (default: the shipped model of family and protocol)"},
       {"family", "", "the family the model must be trained for"},
       {"protocol", "family", "which shipped model of the family: paper or family"},
       {"any_family", "off", "accept a model trained for another family (to measure transfer)"},
       {"fit_check", "on",
        "refuse spaces that hold far less of their input than on the model's own family"},
       {"ensemble", "",
        "more model files or names, comma-separated: the space is the Minkowski mean of every "
        "model's (docs/learning.md, Ensembles)"}},
      [dirs = std::move(model_dirs)](const MethodOptions& options) -> GeneratorPtr {
        OptionReader r("nn", options);
        NnOptions o;
        o.model = r.text("model", "");
        o.family = r.text("family", "");
        o.protocol = r.choice("protocol", o.protocol, {"paper", "family"});
        o.any_family = r.flag("any_family", o.any_family);
        o.fit_check = r.flag("fit_check", o.fit_check);
        o.ensemble = splitList(r.text("ensemble", ""));
        o.model_dirs = dirs;
        r.finish();
        return std::make_shared<NnGenerator>(o);
      });
}

}  // namespace obspace
