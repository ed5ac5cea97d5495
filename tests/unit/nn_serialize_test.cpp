// SPDX-License-Identifier: MIT
// Unit under test: curio::nn serialisation (exact round trip, little-endian layout, rejection
// of corrupted, wrong-version, wrong-kind and mismatched blobs, all-or-nothing loading).
#include <cmath>
#include <cstring>
#include <limits>

#include <gtest/gtest.h>

#include <curio/nn/mlp.hpp>
#include <curio/nn/serialize.hpp>

#include "support/nn_grad_check.hpp"

namespace curio::nn {
namespace {

using curio::testing::random_matrix;

bool bitwise_equal(const Matrix& a, const Matrix& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<size_t>(a.size())) == 0;
}

::testing::AssertionResult throws_with(const std::function<void()>& f, const std::string& needle) {
  try {
    f();
  } catch (const curio::Error& e) {
    if (std::string(e.what()).find(needle) != std::string::npos)
      return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "message '" << e.what() << "' lacks '" << needle << "'";
  }
  return ::testing::AssertionFailure() << "nothing thrown";
}

class NnSerializeTest : public ::testing::Test {
 protected:
  NnSerializeTest() : mlp_("net", {3, 4, 2}) {
    Rng rng(1);
    mlp_.init(rng);
    mlp_.collect(params_);
    // Values that a text format would lose: -0, a denormal, the largest magnitudes a blob
    // may hold, a decimal fraction. (NaN and infinities are refused: NonFiniteValuesAre...)
    Matrix& w = mlp_.layer(0).weight().value;
    w(0, 0) = -0.0;
    w(1, 0) = std::numeric_limits<double>::denorm_min();
    w(2, 0) = 1e15;
    w(3, 0) = -1e15;
    w(0, 1) = std::nextafter(1e15, 0.0);
    w(1, 1) = 0.1;
    for (Parameter* p : params_) p->grad = random_matrix(rng, p->value.rows(), p->value.cols());
    for (int i = 0; i < 3; ++i) adam_.step(params_, 0.01);
  }
  Mlp mlp_;
  ParameterSet params_;
  Adam adam_{AdamOptions{0.8, 0.95, 1e-7, 0.01}};
};

TEST_F(NnSerializeTest, RoundTripIsBitExact) {
  const std::string blob = save_parameters(params_, &adam_);
  Mlp copy("net", {3, 4, 2});
  ParameterSet copy_params;
  copy.collect(copy_params);
  Adam copy_adam;
  load_parameters(blob, copy_params, &copy_adam);
  for (int i = 0; i < params_.size(); ++i)
    EXPECT_TRUE(bitwise_equal(params_[i].value, copy_params[i].value)) << params_[i].name;
  EXPECT_EQ(copy_adam.steps(), 3);
  EXPECT_EQ(copy_adam.options().beta1, 0.8);
  EXPECT_EQ(copy_adam.options().weight_decay, 0.01);
  ASSERT_EQ(copy_adam.first_moments().size(), adam_.first_moments().size());
  for (size_t i = 0; i < adam_.first_moments().size(); ++i) {
    EXPECT_TRUE(bitwise_equal(adam_.first_moments()[i], copy_adam.first_moments()[i]));
    EXPECT_TRUE(bitwise_equal(adam_.second_moments()[i], copy_adam.second_moments()[i]));
  }
  // Saving the loaded copy gives the same bytes: nothing was lost or reordered.
  EXPECT_EQ(save_parameters(copy_params, &copy_adam), blob);
}

TEST_F(NnSerializeTest, LayoutIsLittleEndianWithMagicAndVersion) {
  const std::string blob = save_parameters(params_);
  ASSERT_GT(blob.size(), 16u);
  EXPECT_EQ(blob.substr(0, 8), std::string("CURIONN\n"));
  EXPECT_EQ(blob.substr(8, 4), std::string("\x01\x00\x00\x00", 4));   // version 1
  EXPECT_EQ(blob.substr(12, 4), std::string("\x0a\x00\x00\x00", 4));  // kind length
  EXPECT_EQ(blob.substr(16, 10), "parameters");
  EXPECT_EQ(blob.substr(26, 4), std::string("\x04\x00\x00\x00", 4));  // 4 tensors
  ByteWriter w("x");
  w.f64(1.0);  // 0x3FF0000000000000, least significant byte first
  const std::string one = w.finish();
  EXPECT_EQ(one.substr(17, 8), std::string("\x00\x00\x00\x00\x00\x00\xf0\x3f", 8));
}

TEST_F(NnSerializeTest, CorruptedByteIsRejectedByTheChecksum) {
  std::string blob = save_parameters(params_, &adam_);
  blob[blob.size() / 2] ^= 0x10;
  EXPECT_TRUE(throws_with([&] { load_parameters(blob, params_); }, "checksum mismatch"));
  std::string truncated = save_parameters(params_).substr(0, 40);
  EXPECT_TRUE(throws_with([&] { load_parameters(truncated, params_); }, "checksum mismatch"));
}

TEST_F(NnSerializeTest, WrongVersionAndMagicAreRejectedClearly) {
  std::string blob = save_parameters(params_);
  std::string future = blob;
  future[8] = 2;
  EXPECT_TRUE(throws_with([&] { load_parameters(future, params_); },
                          "format version 2 is not supported (this build reads 1)"));
  std::string bad_magic = blob;
  bad_magic[0] = 'X';
  EXPECT_TRUE(throws_with([&] { load_parameters(bad_magic, params_); }, "not a curio nn file"));
  EXPECT_TRUE(throws_with([&] { load_parameters("", params_); }, "not a curio nn file"));
}

TEST_F(NnSerializeTest, WrongKindIsRejected) {
  ByteWriter w("attribute_heads");
  w.u32(0);
  EXPECT_TRUE(throws_with([&] { load_parameters(w.finish(), params_); },
                          "holds 'attribute_heads', expected 'parameters'"));
}

TEST_F(NnSerializeTest, MismatchedNetworksAreRejectedAndLeftUnchanged) {
  const std::string blob = save_parameters(params_);
  Mlp wider("net", {3, 5, 2});
  ParameterSet wider_params;
  wider.collect(wider_params);
  wider_params[0].value.setConstant(7.0);
  EXPECT_TRUE(throws_with([&] { load_parameters(blob, wider_params); },
                          "parameter 'net.0.weight' is 4 x 3, expected 5 x 3"));
  EXPECT_EQ(wider_params[0].value, Matrix::Constant(5, 3, 7.0)) << "a failed load changed values";
  Mlp renamed("other", {3, 4, 2});
  ParameterSet renamed_params;
  renamed.collect(renamed_params);
  EXPECT_TRUE(throws_with([&] { load_parameters(blob, renamed_params); },
                          "is 'net.0.weight', expected 'other.0.weight'"));
  Adam adam;
  EXPECT_TRUE(throws_with([&] { load_parameters(blob, params_, &adam); }, "no Adam state"));
}

TEST(NnByteReaderTest, ReadsPastTheEndAndTrailingBytesThrow) {
  ByteWriter w("k");
  w.u32(5);
  w.str("abc");
  const std::string blob = w.finish();
  ByteReader r(blob, "k", "test blob");
  EXPECT_EQ(r.u32(), 5u);
  EXPECT_THROW(r.expect_end(), curio::Error);
  EXPECT_EQ(r.str(), "abc");
  r.expect_end();
  EXPECT_TRUE(throws_with([&] { r.u8(); }, "test blob: unexpected end of data"));
}

TEST(NnByteReaderTest, RngStateRoundTrips) {
  Rng rng(9);
  rng.normal();  // leaves a spare normal in the state
  ByteWriter w("rng");
  write_rng(w, rng);
  const std::string blob = w.finish();
  ByteReader r(blob, "rng", "rng");
  Rng back(0);
  read_rng(r, back);
  EXPECT_EQ(back.normal(), rng.normal());
  EXPECT_EQ(back.next_u64(), rng.next_u64());
}

}  // namespace
// A blob whose checksum is right but whose values are not numbers a network can hold (NaN,
// an infinity, 1e300) is refused, naming the matrix, and the network keeps its weights.
TEST_F(NnSerializeTest, NonFiniteOrHugeValuesAreRefusedAndLeaveTheNetwork) {
  for (const double bad : {std::numeric_limits<double>::quiet_NaN(),
                           std::numeric_limits<double>::infinity(), -1e300, 2e30}) {
    Mlp other("net", {3, 4, 2});
    Rng rng(2);
    other.init(rng);
    ParameterSet other_params;
    other.collect(other_params);
    other.layer(1).weight().value(0, 0) = bad;
    const std::string blob = save_parameters(other_params);
    const Matrix before = params_[0].value;
    EXPECT_TRUE(
        throws_with([&] { load_parameters(blob, params_); }, "every stored value must be finite"))
        << bad;
    EXPECT_TRUE(params_[0].value == before) << "a refused blob changed the network";
  }
}

}  // namespace curio::nn
