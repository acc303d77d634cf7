// Build step of test_model_export: exports every case of export_cases.hpp into OUT_DIR as a
// header, and writes OUT_DIR/exported_models.hpp, which includes them all and lists them.
//
//   export_models_tool URDF_DIR OUT_DIR
#include <cstdio>
#include <fstream>

#include "export_cases.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: export_models_tool URDF_DIR OUT_DIR\n");
    return 2;
  }
  const std::string urdf_dir = argv[1], out_dir = argv[2];
  try {
    std::ofstream index(out_dir + "/exported_models.hpp");
    index << "#pragma once\n#include \"export_cases.hpp\"\n";
    std::string table;
    for (const auto& c : kinstack::test::exportCases()) {
      const kinstack::RobotModel model = kinstack::test::loadExportCase(c, urdf_dir);
      std::ofstream(out_dir + "/" + c.name + ".hpp")
          << kinstack::exportModelHeader(model, c.name, c.file + ", tip " + c.tip + ", base " + c.preset);
      index << "#include \"" << c.name << ".hpp\"\n";
      table += "    {\"" + c.name + "\", &kinstack_models::" + c.name + "},\n";
    }
    index << "namespace kinstack {\nnamespace test {\n"
          << "struct ExportedModel {\n  const char* name;\n  RobotModel (*make)();\n};\n"
          << "inline const std::vector<ExportedModel>& exportedModels() {\n"
          << "  static const std::vector<ExportedModel> models{\n" << table << "  };\n  return models;\n}\n"
          << "}  // namespace test\n}  // namespace kinstack\n";
    if (!index) throw std::runtime_error("cannot write " + out_dir + "/exported_models.hpp");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "export_models_tool: %s\n", e.what());
    return 1;
  }
  return 0;
}
