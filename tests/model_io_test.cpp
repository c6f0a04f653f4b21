// The model file: bit-identical round trips, and every kind of malformed file rejected with a
// message that names the offending field.
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "fuzz/model_fuzz_body.hpp"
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
       {"field 'base.mu'", "expected a number in [0.001, 1000]", "string"}},
      {"mu negative",
       [](Json& j) { j["base"]["mu"] = -1.0; },
       {"field 'base.mu'", "expected a number in [0.001, 1000]", "found -1"}},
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
       {"field 'architecture.blocks'", "expected an integer in [1, 256]", "found 0"}},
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

// Integer fields are compared without a conversion that could wrap, and each error names the
// field and its range.
TEST_F(ModelIo, IntegerFieldsAreRangeChecked) {
  const std::string valid = ModelToJsonString(RandomModel());
  // Replaces the text of one field's value (nlohmann would print 2^64 - 1 as an unsigned number,
  // but 1e30 or -2^63 are easier to write literally).
  auto with = [&](const std::string& key_in_object, const std::string& key,
                  const std::string& literal) {
    Json j = Json::parse(valid);
    j[key_in_object][key] = "@value@";
    std::string text = j.dump();
    text.replace(text.find("\"@value@\""), 9, literal);
    return LoadError(text);
  };
  struct Case {
    const char* object;
    const char* key;
    const char* literal;
    std::vector<std::string> expected;
  };
  const std::vector<Case> cases = {
      // Was read as -1 (clockwise) without a word.
      {"base", "direction", "18446744073709551615",
       {"field 'base.direction'", "+1 or -1", "18446744073709551615"}},
      {"base", "direction", "18446744073709551617", {"field 'base.direction'", "+1 or -1"}},
      {"base", "direction", "-9223372036854775808", {"field 'base.direction'", "+1 or -1"}},
      {"base", "direction", "4294967295", {"field 'base.direction'", "+1 or -1"}},
      {"base", "direction", "1.0", {"field 'base.direction'", "+1 or -1"}},
      {"architecture", "blocks", "18446744073709551615",
       {"field 'architecture.blocks'", "[1, 256]", "18446744073709551615"}},
      {"architecture", "blocks", "4294967297", {"field 'architecture.blocks'", "[1, 256]"}},
      {"architecture", "width", "-9223372036854775808",
       {"field 'architecture.width'", "[1, 4096]"}},
      {"architecture", "width", "4097", {"field 'architecture.width'", "[1, 4096]", "4097"}},
      {"architecture", "depth", "17", {"field 'architecture.depth'", "[1, 16]"}},
      {"architecture", "depth", "1e30", {"field 'architecture.depth'", "[1, 16]"}},
      {"architecture", "fourier_frequencies", "65",
       {"field 'architecture.fourier_frequencies'", "[0, 64]"}},
  };
  for (const Case& c : cases) {
    const std::string error = with(c.object, c.key, c.literal);
    ASSERT_FALSE(error.empty()) << c.key << " = " << c.literal << ": loaded";
    for (const std::string& piece : c.expected) {
      EXPECT_NE(error.find(piece), std::string::npos)
          << c.literal << ": '" << error << "' lacks '" << piece << "'";
    }
  }
  // The version: a huge unsigned value is not version 1 modulo 2^64.
  Json j = Json::parse(valid);
  j["version"] = "@value@";
  std::string text = j.dump();
  text.replace(text.find("\"@value@\""), 9, "18446744073709551617");  // beyond 64 bits: a float
  EXPECT_NE(LoadError(text).find("field 'version'"), std::string::npos) << LoadError(text);
  j["version"] = std::numeric_limits<std::uint64_t>::max();
  EXPECT_NE(LoadErrorOf(j).find("field 'version'"), std::string::npos);
  // Both spellings of the directions still load.
  j = Json::parse(valid);
  j["base"]["direction"] = 1;
  EXPECT_EQ(ModelFromJsonString(j.dump(), "m").base.direction, 1);
  j["base"]["direction"] = -1;
  EXPECT_EQ(ModelFromJsonString(j.dump(), "m").base.direction, -1);
}

// An architecture whose parameter count wrapped an int: refused with the count and the limit,
// before the parameters are read.
TEST_F(ModelIo, ParameterCountIsCheckedInSixtyFourBits) {
  Json j = Json::parse(ModelToJsonString(RandomModel()));
  j["architecture"]["blocks"] = 16;
  j["architecture"]["width"] = 4096;
  j["architecture"]["depth"] = 16;
  j["architecture"]["fourier_frequencies"] = 0;
  const std::string error = LoadErrorOf(j);
  EXPECT_NE(error.find("field 'architecture'"), std::string::npos) << error;
  EXPECT_NE(error.find("8055554112 parameters"), std::string::npos) << error;
  EXPECT_NE(error.find("at most 8388608"), std::string::npos) << error;
  // Smaller, within int, but still past the limit.
  j["architecture"]["width"] = 2048;
  j["architecture"]["depth"] = 3;
  EXPECT_NE(LoadErrorOf(j).find("at most 8388608"), std::string::npos) << LoadErrorOf(j);
}

// Real fields: finite and in the documented ranges, the field and the range in the message and
// numbers printed short (not as 309 digits).
TEST_F(ModelIo, RealFieldsAreRangeChecked) {
  const Json valid = Json::parse(ModelToJsonString(RandomModel()));
  const std::vector<Malformation> cases = {
      {"scale huge",
       [](Json& j) { j["normalisation"]["scale"] = 1e308; },
       {"field 'normalisation.scale'", "[1e-12, 1e+12]", "1e+308"}},
      {"scale tiny",
       [](Json& j) { j["normalisation"]["scale"] = 1e-300; },
       {"field 'normalisation.scale'", "[1e-12, 1e+12]"}},
      {"normalisation centre",
       [](Json& j) { j["normalisation"]["centre"][0] = -1e300; },
       {"field 'normalisation.centre[0]'", "[-1e+12, 1e+12]"}},
      {"radius huge",
       [](Json& j) { j["base"]["radius"] = 1e308; },
       {"field 'base.radius'", "[0.001, 1000]"}},
      {"radius 1e155", [](Json& j) { j["base"]["radius"] = 1e155; }, {"field 'base.radius'"}},
      {"base centre",
       [](Json& j) { j["base"]["centre"][1] = 1e200; },
       {"field 'base.centre[1]'", "[-1000, 1000]"}},
      {"mu huge", [](Json& j) { j["base"]["mu"] = 1e300; }, {"field 'base.mu'"}},
      {"alpha tiny", [](Json& j) { j["base"]["alpha"] = 1e-300; }, {"field 'base.alpha'"}},
      {"speed huge",
       [](Json& j) { j["base"]["angular_speed"] = 1e308; },
       {"field 'base.angular_speed'", "[0.001, 1000]"}},
      {"clamp", [](Json& j) { j["architecture"]["clamp"] = 21; }, {"(0, 20]"}},
      {"translation",
       [](Json& j) { j["T_world_surface"][1][3] = 1e300; },
       {"field 'T_world_surface[1][3]'", "[-1e+12, 1e+12]"}},
  };
  for (const Malformation& c : cases) {
    Json j = valid;
    c.mutate(j);
    const std::string error = LoadErrorOf(j);
    ASSERT_FALSE(error.empty()) << c.name << ": loaded";
    EXPECT_LT(error.size(), 300u) << c.name << ": " << error;
    for (const std::string& piece : c.expected) {
      EXPECT_NE(error.find(piece), std::string::npos)
          << c.name << ": '" << error << "' lacks '" << piece << "'";
    }
  }
  // The same ranges hold for a model made in memory.
  Model m = RandomModel();
  m.normalisation.scale = 1e308;
  std::string why;
  EXPECT_FALSE(m.IsValid(&why));
  EXPECT_NE(why.find("normalisation.scale"), std::string::npos) << why;
  m = RandomModel();
  m.base.radius = 1e155;
  EXPECT_FALSE(m.IsValid(&why));
  EXPECT_NE(why.find("radius must be a number in [0.001, 1000], found 1e+155"), std::string::npos)
      << why;
  m = RandomModel();
  m.X_WS.translation().x() = 1e300;
  EXPECT_FALSE(m.IsValid(&why));
  EXPECT_NE(why.find("T_world_surface"), std::string::npos) << why;
  EXPECT_THROW(Model::Identity(1e308), InputError);
  EXPECT_THROW(Model::Identity(1.0, Eigen::Vector2d(1e300, 0.0)), InputError);
}

// Finite but huge weights: the file is well formed, but its network overflows on the base cycle.
// The reader refuses it naming the file and the field, and so do the uses of a model made in
// memory: the policy (its learned cycle) and the adaptive image of its circle that eval measures.
TEST_F(ModelIo, OverflowingWeightsAreRefusedWhereTheyAreUsed) {
  Model model = RandomModel();
  model.parameters.setConstant(1e200);
  const std::string error = LoadError(ModelToJsonString(model));
  EXPECT_EQ(error.rfind("model.json: field 'parameters': ", 0), 0u) << error;
  EXPECT_NE(error.find("learned cycle is unusable at sample"), std::string::npos) << error;
  try {
    const Policy policy(model);
    ADD_FAILURE() << "expected sddt::Error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_TRUE(what.find("farther than 1e+06") != std::string::npos ||
                what.find("not finite") != std::string::npos)
        << what;
  }
  CouplingInn inn(model.architecture);
  inn.set_parameters(model.parameters);
  EXPECT_THROW(SampleImageOfCircle(inn, model.base.centre, model.base.radius, 1e-6), Error);
  // Moderate weights still load: the check is about double precision, not about the shape.
  model.parameters = RandomModel().parameters * 3.0;
  EXPECT_EQ(LoadError(ModelToJsonString(model)), "");
}

TEST_F(ModelIo, DirectoriesAndOversizedFilesAreNotRead) {
  try {
    LoadModel(dir_.string());
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
  }
  // A sparse file just past the limit is refused by its size, without reading it.
  const std::string big = (dir_ / "big.json").string();
  { std::ofstream(big) << "{"; }
  fs::resize_file(big, Model::kMaxFileBytes + 1);
  try {
    LoadModel(big);
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("at most 256 MiB"), std::string::npos) << e.what();
  }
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

// The fuzz_model corpus and every crash it found, replayed through the fuzzer's own body
// (tests/fuzz/model_fuzz_body.hpp): a reader that throws anything but sddt::Error, or a loaded
// model that computes a NaN, fails here without clang.
TEST(ModelFuzzCorpus, ReplaysWithoutCrashing) {
  const fs::path fuzz = fs::path(SDDT_SOURCE_DIR) / "tests" / "fuzz";
  int replayed = 0, regressions = 0;
  for (const char* top : {"corpus", "regressions"}) {
    const fs::path dir = fuzz / top / "model";
    if (!fs::is_directory(dir)) continue;
    for (const auto& entry : fs::directory_iterator(dir)) {
      std::ifstream in(entry.path(), std::ios::binary);
      const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      SCOPED_TRACE(entry.path().string());
      fuzz::FuzzModel(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
      ++replayed;
      if (std::string(top) == "regressions") ++regressions;
    }
  }
  EXPECT_GE(replayed, 50);
  EXPECT_GE(regressions, 1);
}

}  // namespace
}  // namespace sddt
