// The model file: bit-identical round trips, and every kind of malformed file rejected with a
// message that names the offending field.
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "sddt/error.hpp"
#include "sddt/model.hpp"
#include "sddt/policy.hpp"

namespace sddt {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

class ModelIo : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("sddt_model_io_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  static Model RandomModel() {
    InnArchitecture arch;
    arch.blocks = 3;
    arch.width = 8;
    arch.depth = 2;
    arch.fourier_frequencies = 1;
    arch.clamp = 1.5;
    arch.activation = Activation::kSilu;
    Model model = Model::Identity(0.37, Eigen::Vector2d(12.5, -3.25), arch);
    CouplingInn inn(arch);
    inn.Initialise(99, 0.3);
    model.parameters = inn.parameters();
    model.base.mu = 0.731;
    model.base.alpha = 1.0 / 3.0;
    model.base.angular_speed = 0.1 + 1e-17;
    model.base.direction = -1;
    model.X_WS.linear() =
        Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.2, -1.0, 0.3).normalized()).toRotationMatrix();
    model.X_WS.translation() = Eigen::Vector3d(0.1, 0.2, 1.0 / 7.0);
    model.provenance_json = R"({"sketch":"whale.csv","solver":{"name":"ipopt","iterations":42}})";
    return model;
  }

  // The error message of loading `text`, or "" when it loads.
  static std::string LoadError(const std::string& text) {
    try {
      ModelFromJsonString(text, "model.json");
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  static std::string LoadErrorOf(const Json& j) { return LoadError(j.dump()); }

  fs::path dir_;
};

bool BitIdentical(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

TEST_F(ModelIo, IdentityModel) {
  InnArchitecture arch;
  arch.blocks = 2;
  arch.width = 4;
  const Model model = Model::Identity(2.0, Eigen::Vector2d(1.0, 1.0), arch);
  EXPECT_TRUE(BitIdentical(model.parameters, CouplingInn(arch).parameters()));
  EXPECT_EQ(model.normalisation.scale, 2.0);
  EXPECT_EQ(model.normalisation.centre, Eigen::Vector2d(1.0, 1.0));
  EXPECT_EQ(model.base.radius, 1.0);
  EXPECT_EQ(model.base.centre, Eigen::Vector2d::Zero());
  EXPECT_TRUE(model.X_WS.isApprox(Eigen::Isometry3d::Identity()));
  std::string why;
  EXPECT_TRUE(model.IsValid(&why)) << why;
  EXPECT_THROW(Model::Identity(0.0), InputError);
  EXPECT_THROW(Model::Identity(-1.0), InputError);
  EXPECT_THROW(Model::Identity(NAN), InputError);
}

TEST_F(ModelIo, RoundTripIsBitIdentical) {
  const Model model = RandomModel();
  const std::string path = (dir_ / "model.json").string();
  SaveModel(model, path);
  const Model loaded = LoadModel(path);
  EXPECT_TRUE(BitIdentical(model.parameters, loaded.parameters));
  EXPECT_TRUE(BitIdentical(model.X_WS.matrix(), loaded.X_WS.matrix()));
  EXPECT_EQ(loaded.base.mu, model.base.mu);
  EXPECT_EQ(loaded.base.alpha, model.base.alpha);
  EXPECT_EQ(loaded.base.angular_speed, model.base.angular_speed);
  EXPECT_EQ(loaded.base.direction, -1);
  EXPECT_EQ(loaded.normalisation.centre, model.normalisation.centre);
  EXPECT_EQ(loaded.normalisation.scale, model.normalisation.scale);
  EXPECT_EQ(loaded.architecture.Describe(), model.architecture.Describe());
  EXPECT_EQ(loaded.architecture.activation, Activation::kSilu);
  EXPECT_EQ(Json::parse(loaded.provenance_json), Json::parse(model.provenance_json));
  // Saving the loaded model writes the same bytes.
  EXPECT_TRUE(ModelToJsonString(loaded) == ModelToJsonString(model));

  // And the policies agree bit for bit, single point and batched, surface and world.
  const Policy a(model), b(loaded);
  PolicyWorkspace wa = a.MakeWorkspace(), wb = b.MakeWorkspace();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  Eigen::Matrix3Xd points(3, 200);
  for (int k = 0; k < points.cols(); ++k) {
    points.col(k) << 12.5 + uni(rng), 0.3 * uni(rng), -3.25 + uni(rng);
    const Eigen::Vector3d p = points.col(k);
    EXPECT_TRUE(BitIdentical(a.Velocity(p, wa), b.Velocity(p, wb)));
    EXPECT_TRUE(BitIdentical(a.VelocityWorld(p, wa), b.VelocityWorld(p, wb)));
  }
  EXPECT_TRUE(BitIdentical(a.Velocity(points), b.Velocity(points)));
  EXPECT_TRUE(BitIdentical(a.LimitCycle(100), b.LimitCycle(100)));
}

TEST_F(ModelIo, SaveReplacesAtomicallyAndReportsUnwritablePaths) {
  const std::string path = (dir_ / "model.json").string();
  SaveModel(Model::Identity(1.0), path);
  SaveModel(RandomModel(), path);
  EXPECT_EQ(LoadModel(path).base.direction, -1);
  int files = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir_)) ++files;
  EXPECT_EQ(files, 1) << "no temporary file is left behind";
  const std::string bad = (dir_ / "no_such_dir" / "model.json").string();
  try {
    SaveModel(Model::Identity(1.0), bad);
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
  }
  // An invalid model is never written.
  Model invalid = Model::Identity(1.0);
  invalid.base.mu = -1.0;
  EXPECT_THROW(SaveModel(invalid, path), InputError);
  EXPECT_EQ(LoadModel(path).base.direction, -1);
}

TEST_F(ModelIo, MissingOrUnreadableFile) {
  const std::string path = (dir_ / "absent.json").string();
  try {
    LoadModel(path);
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  std::ofstream(dir_ / "garbage.json") << "{\"format\": \"sddt-model\", ";
  try {
    LoadModel((dir_ / "garbage.json").string());
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("garbage.json: not valid JSON"), std::string::npos)
        << e.what();
  }
}

// Each mutation of a valid file and a piece the error message must contain.
struct Malformation {
  const char* name;
  std::function<void(Json&)> mutate;
  std::vector<std::string> expected;
};

TEST_F(ModelIo, MalformedFilesNameTheField) {
  const Json valid = Json::parse(ModelToJsonString(RandomModel()));
  ASSERT_EQ(LoadErrorOf(valid), "");
  const std::vector<Malformation> cases = {
      {"missing mu", [](Json& j) { j["base"].erase("mu"); }, {"field 'base.mu'", "missing"}},
      {"mu wrong type",
       [](Json& j) { j["base"]["mu"] = "fast"; },
       {"field 'base.mu'", "expected a positive number", "string"}},
      {"mu negative",
       [](Json& j) { j["base"]["mu"] = -1.0; },
       {"field 'base.mu'", "expected a positive number"}},
      {"alpha zero", [](Json& j) { j["base"]["alpha"] = 0; }, {"field 'base.alpha'"}},
      {"radius missing", [](Json& j) { j["base"].erase("radius"); }, {"field 'base.radius'"}},
      {"centre length",
       [](Json& j) {
         j["base"]["centre"] = {1, 2, 3};
       },
       {"field 'base.centre'", "2 numbers"}},
      {"centre entry",
       [](Json& j) { j["base"]["centre"][1] = nullptr; },
       {"field 'base.centre[1]'"}},
      {"direction",
       [](Json& j) { j["base"]["direction"] = 0; },
       {"field 'base.direction'", "+1 or -1"}},
      {"angular speed",
       [](Json& j) { j["base"]["angular_speed"] = -2; },
       {"field 'base.angular_speed'"}},
      {"base not object", [](Json& j) { j["base"] = 3; }, {"field 'base'", "object"}},
      {"wrong version", [](Json& j) { j["version"] = 2; }, {"field 'version'", "version 2", "1"}},
      {"version string", [](Json& j) { j["version"] = "1"; }, {"field 'version'"}},
      {"missing version", [](Json& j) { j.erase("version"); }, {"field 'version'", "missing"}},
      {"wrong format", [](Json& j) { j["format"] = "something-else"; }, {"field 'format'"}},
      {"parameter count",
       [](Json& j) { j["parameters"].erase(j["parameters"].size() - 1); },
       {"field 'parameters'", "expected " + std::to_string(RandomModel().parameters.size())}},
      {"parameter type", [](Json& j) { j["parameters"][5] = "x"; }, {"field 'parameters[5]'"}},
      {"parameters object",
       [](Json& j) { j["parameters"] = Json::object(); },
       {"field 'parameters'", "array"}},
      {"blocks zero",
       [](Json& j) { j["architecture"]["blocks"] = 0; },
       {"field 'architecture.blocks'", "positive integer"}},
      {"width float",
       [](Json& j) { j["architecture"]["width"] = 2.5; },
       {"field 'architecture.width'"}},
      {"depth missing",
       [](Json& j) { j["architecture"].erase("depth"); },
       {"field 'architecture.depth'"}},
      {"fourier negative",
       [](Json& j) { j["architecture"]["fourier_frequencies"] = -1; },
       {"field 'architecture.fourier_frequencies'"}},
      {"clamp",
       [](Json& j) { j["architecture"]["clamp"] = "big"; },
       {"field 'architecture.clamp'"}},
      {"activation",
       [](Json& j) { j["architecture"]["activation"] = "relu"; },
       {"field 'architecture.activation'", "relu"}},
      {"scale", [](Json& j) { j["normalisation"]["scale"] = 0; }, {"field 'normalisation.scale'"}},
      {"normalisation centre",
       [](Json& j) { j["normalisation"].erase("centre"); },
       {"field 'normalisation.centre'"}},
      {"non-rigid",
       [](Json& j) { j["T_world_surface"][0][0] = 1.01; },
       {"field 'T_world_surface'", "rigid"}},
      {"last row",
       [](Json& j) { j["T_world_surface"][3][0] = 0.5; },
       {"field 'T_world_surface'", "last row"}},
      {"reflection",
       [](Json& j) {
         for (int c = 0; c < 3; ++c)
           j["T_world_surface"][2][c] = -j["T_world_surface"][2][c].get<double>();
       },
       {"field 'T_world_surface'", "reflection"}},
      {"transform shape",
       [](Json& j) { j["T_world_surface"].erase(3); },
       {"field 'T_world_surface'", "4x4"}},
      {"transform entry",
       [](Json& j) { j["T_world_surface"][1][2] = true; },
       {"field 'T_world_surface[1][2]'"}},
      {"provenance",
       [](Json& j) { j["provenance"] = "from a napkin"; },
       {"field 'provenance'", "object"}},
  };
  for (const Malformation& c : cases) {
    Json j = valid;
    c.mutate(j);
    const std::string error = LoadErrorOf(j);
    ASSERT_FALSE(error.empty()) << c.name << ": loaded";
    EXPECT_EQ(error.rfind("model.json: ", 0), 0u) << c.name << ": " << error;
    for (const std::string& piece : c.expected) {
      EXPECT_NE(error.find(piece), std::string::npos)
          << c.name << ": '" << error << "' lacks '" << piece << "'";
    }
  }
  EXPECT_NE(LoadError("[1, 2]").find("top level"), std::string::npos);
  EXPECT_NE(LoadError("not json at all").find("model.json: not valid JSON"), std::string::npos);
  EXPECT_NE(LoadError("").find("not valid JSON"), std::string::npos);
  // A file without provenance loads, and has none.
  Json j = valid;
  j.erase("provenance");
  EXPECT_EQ(LoadErrorOf(j), "");
  EXPECT_TRUE(ModelFromJsonString(j.dump(), "m").provenance_json.empty());
}

TEST_F(ModelIo, IsValidChecksEverything) {
  std::string why;
  Model m = RandomModel();
  EXPECT_TRUE(m.IsValid(&why)) << why;
  m.parameters[3] = NAN;
  EXPECT_FALSE(m.IsValid(&why));
  EXPECT_NE(why.find("parameters"), std::string::npos);
  m = RandomModel();
  m.X_WS.matrix()(0, 1) += 1e-6;
  EXPECT_FALSE(m.IsValid(&why));
  EXPECT_NE(why.find("T_world_surface"), std::string::npos);
  m = RandomModel();
  m.provenance_json = "[1]";
  EXPECT_FALSE(m.IsValid(&why));
  EXPECT_THROW(ModelToJsonString(m), InputError);
}

}  // namespace
}  // namespace sddt
