// yaml2json IN OUT: converts proto/openapi.yaml to JSON for the stdlib-only Python checker.
// Plain scalars become numbers/booleans/null when they parse as such; quoted scalars stay strings.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

namespace {

nlohmann::json Convert(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Map: {
      nlohmann::json o = nlohmann::json::object();
      for (auto it = n.begin(); it != n.end(); ++it) o[it->first.as<std::string>()] = Convert(it->second);
      return o;
    }
    case YAML::NodeType::Sequence: {
      nlohmann::json a = nlohmann::json::array();
      for (const auto& x : n) a.push_back(Convert(x));
      return a;
    }
    case YAML::NodeType::Scalar: {
      const std::string& s = n.Scalar();
      if (n.Tag() == "!") return s;  // quoted
      if (s == "true") return true;
      if (s == "false") return false;
      if (s == "null" || s == "~") return nullptr;
      try {
        size_t pos = 0;
        const long long i = std::stoll(s, &pos);
        if (pos == s.size()) return i;
        const double d = std::stod(s, &pos);
        if (pos == s.size()) return d;
      } catch (const std::exception&) {
      }
      return s;
    }
    default:
      return nullptr;
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: yaml2json IN.yaml OUT.json\n";
    return 2;
  }
  try {
    const nlohmann::json j = Convert(YAML::LoadFile(argv[1]));
    std::ofstream out(argv[2]);
    out << j.dump(1) << "\n";
    return out ? 0 : 1;
  } catch (const YAML::Exception& e) {
    std::cerr << argv[1] << ":" << e.mark.line + 1 << ": " << e.msg << "\n";
    return 1;
  }
}
