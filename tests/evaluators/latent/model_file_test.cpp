// The model file without a network: a header and payload written and read back, and every kind of
// bad file refused with its one-line message.
#include "eqbench/latent/model_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "eqbench/datasets/input_error.hpp"
#include "expectations.hpp"

namespace eqbench::latent {
namespace {

namespace fs = std::filesystem;
using testing::Checksum;
using testing::Kind;
using testing::Length;

class ModelFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("eqbench-model-file-" + std::to_string(std::random_device{}()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  static ModelHeader Header() {
    ModelHeader h;
    h.config.input_length = 3;
    h.config.latent_dim = 2;
    h.dataset.checksum = "abc123";
    h.dataset.train_units = {1, 2};
    h.dataset.dt_ps = 10.0;
    h.dataset.ui_ps = 156.25;
    h.input_mean = 0.25;
    h.input_std = 0.5;
    h.geometry = LatentGeometry::FromLatents(std::vector<double>{0, 0, 1, 1, 2, 0}, 2,
                                             std::vector<unsigned char>{1, 1, 1}, 4, 8, 1);
    h.tensors = {{"a", {2, 3}}, {"b", {2}}};
    return h;
  }

  fs::path Write(const std::string& name, const ModelHeader& header = Header()) {
    const fs::path file = dir_ / name;
    WriteModelFile(file, header, {1, 2, 3, 4, 5, 6, 7, 8});
    return file;
  }

  // The message ReadModelHeader throws for `file`.
  static std::string Refusal(const fs::path& file, const ModelExpectations& expected = {}, bool verify = true) {
    try {
      ReadModelHeader(file, expected, verify);
    } catch (const InputError& e) {
      return e.what();
    }
    return "accepted";
  }

  static std::string Bytes(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }

  static void Overwrite(const fs::path& file, const std::string& bytes) {
    std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
  }

  fs::path dir_;
};

TEST_F(ModelFileTest, RoundTrip) {
  const fs::path file = Write("m.model");
  const ModelHeader read = ReadModelHeader(file, {}, true);
  const ModelHeader written = Header();
  EXPECT_EQ(read.config.input_length, 3u);
  EXPECT_EQ(read.dataset.train_units, written.dataset.train_units);
  EXPECT_EQ(read.geometry.anchor, written.geometry.anchor);  // doubles read back bit for bit
  EXPECT_EQ(read.geometry.projections, written.geometry.projections);
  EXPECT_EQ(read.input_std, 0.5);
  EXPECT_EQ(ReadModelPayload(file, read), (std::vector<float>{1, 2, 3, 4, 5, 6, 7, 8}));
  EXPECT_EQ(read.payload_bytes, 32u);
}

TEST_F(ModelFileTest, ATruncatedFileIsRefused) {
  const fs::path file = Write("m.model");
  const std::string bytes = Bytes(file);
  Overwrite(file, bytes.substr(0, bytes.size() - 5));
  EXPECT_EQ(Refusal(file), file.string() + ": truncated: the header announces 32 bytes of weights, the file holds 27");
  Overwrite(file, bytes.substr(0, 40));
  EXPECT_NE(Refusal(file).find("truncated: the header is"), std::string::npos) << Refusal(file);
}

TEST_F(ModelFileTest, ExtraBytesAreRefused) {
  const fs::path file = Write("m.model");
  Overwrite(file, Bytes(file) + "xx");
  EXPECT_NE(Refusal(file).find("34 bytes of weights where the header announces 32"), std::string::npos);
}

TEST_F(ModelFileTest, ADamagedPayloadIsRefused) {
  const fs::path file = Write("m.model");
  std::string bytes = Bytes(file);
  bytes[bytes.size() - 3] ^= 0x40;
  Overwrite(file, bytes);
  EXPECT_EQ(Refusal(file), file.string() + ": the weights do not match their checksum (a damaged file)");
  EXPECT_EQ(Refusal(file, {}, false), "accepted");  // the header alone does not read the weights
}

TEST_F(ModelFileTest, AnotherFileOrFormatIsRefused) {
  const fs::path file = dir_ / "x.model";
  Overwrite(file, "PK\x03\x04 a zip");
  EXPECT_NE(Refusal(file).find("not an eqbench latent model"), std::string::npos);
  Overwrite(file, "eqbench-latent-model 1\n10\n{}");  // a model of the format before the envelope input
  EXPECT_NE(Refusal(file).find("model format 'eqbench-latent-model 1', this eqbench reads 'eqbench-latent-model 2'"),
            std::string::npos);
  Overwrite(file, "eqbench-latent-model 2\nten\n{}");
  EXPECT_NE(Refusal(file).find("line 2: 'ten' is not the header's length"), std::string::npos);
  Overwrite(file, "eqbench-latent-model 2\n2\n{}");
  EXPECT_NE(Refusal(file).find("model header: 'config' is missing or not an object"), std::string::npos);
  EXPECT_NE(Refusal(dir_ / "missing.model").find("cannot open the model file"), std::string::npos);
}

TEST_F(ModelFileTest, AMalformedHeaderNamesTheKey) {
  ModelHeader header = Header();
  const fs::path file = Write("m.model", header);
  std::string bytes = Bytes(file);
  const std::size_t at = bytes.find("\"latent_dim\":2");
  ASSERT_NE(at, std::string::npos);
  bytes.replace(at, 14, "\"latent_dim\":\"2\"");
  // Keep the length line right: the header grew by two bytes.
  const std::size_t line2 = bytes.find('\n') + 1;
  const std::size_t end2 = bytes.find('\n', line2);
  const std::size_t length = std::stoull(bytes.substr(line2, end2 - line2)) + 2;
  bytes.replace(line2, end2 - line2, std::to_string(length));
  Overwrite(file, bytes);
  EXPECT_NE(Refusal(file).find("model header: key 'latent_dim' has the wrong type"), std::string::npos)
      << Refusal(file);
}

TEST_F(ModelFileTest, ExpectationsAreChecked) {
  const fs::path file = Write("m.model");
  EXPECT_EQ(Refusal(file, Kind(EncoderKind::kAe)), file.string() + ": an encoder of kind 'ib', not 'ae' as asked");
  EXPECT_EQ(Refusal(file, Length(10000)), file.string() + ": trained on windows of 3 samples, not 10000");
  EXPECT_EQ(Refusal(file, Checksum("def456")),
            file.string() + ": trained on another dataset (checksum abc123), not this one (def456)");
  EXPECT_EQ(Refusal(file, ModelExpectations{EncoderKind::kIb, 3, "abc123"}), "accepted");
}

TEST_F(ModelFileTest, TensorsThatDoNotFillThePayloadAreRefused) {
  ModelHeader header = Header();
  EXPECT_THROW(WriteModelFile(dir_ / "m.model", header, {1, 2, 3}), std::invalid_argument);
}

}  // namespace
}  // namespace eqbench::latent
