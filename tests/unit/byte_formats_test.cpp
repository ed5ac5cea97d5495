// SPDX-License-Identifier: MIT
// Little-endian fields (curio/io/little_endian.hpp) and train_state.bin, which is written
// with them (engine/training/train_state.hpp): the bytes are fixed whatever the host.
#include <cstdint>
#include <string>

#include <gtest/gtest.h>

#include <curio/errors.hpp>
#include <curio/io/little_endian.hpp>

#include "engine/training/train_state.hpp"

namespace {

TEST(LittleEndian, LeastSignificantByteFirstWhateverTheHost) {
  std::string s;
  curio::append_le(s, 0x01020304u, 4);
  curio::append_le(s, 0x0a0b0c0d0e0f1011ull, 8);
  EXPECT_EQ(s, std::string("\x04\x03\x02\x01\x11\x10\x0f\x0e\x0d\x0c\x0b\x0a", 12));
  EXPECT_EQ(curio::load_le(s.data(), 4), 0x01020304u);
  EXPECT_EQ(curio::load_le(s.data() + 4, 8), 0x0a0b0c0d0e0f1011ull);
  // 1.0 is 0x3ff0000000000000 in IEEE-754 binary64.
  std::string one;
  curio::append_le(one, curio::double_bits(1.0), 8);
  EXPECT_EQ(one, std::string("\0\0\0\0\0\0\xf0\x3f", 8));
}

TEST(LittleEndian, TheCursorReadsBackInOrderAndRefusesToReadPastTheEnd) {
  std::string s;
  curio::append_le(s, static_cast<uint32_t>(-7), 4);
  curio::append_le(s, curio::double_bits(-2.5), 8);
  curio::append_le(s, 3, 8);
  s += "abc";
  curio::LittleEndianCursor in(s, "truncated");
  EXPECT_EQ(in.i32(), -7);
  EXPECT_EQ(in.f64(), -2.5);
  EXPECT_EQ(in.raw(in.u64()), "abc");
  EXPECT_TRUE(in.at_end());
  EXPECT_THROW(in.u32(), curio::Error);
  // A corrupt length near 2^64 must fail, not wrap the bounds check.
  std::string huge;
  curio::append_le(huge, ~0ull, 8);
  curio::LittleEndianCursor bad(huge, "truncated");
  const uint64_t n = bad.u64();
  try {
    bad.raw(n);
    FAIL() << "a length past the end was read";
  } catch (const curio::Error& e) {
    EXPECT_STREQ(e.what(), "truncated");
  }
}

curio::TrainState sample_state() {
  curio::TrainState st;
  st.config_hash = "hash";
  st.episodes_done = 7;
  st.best_validation = 0.25;
  st.best_episode = 5;
  st.policy_state = std::string("p\0q", 3);
  st.best_policy_state = "best";
  st.curves = "episode,reward\n1,0.5\n";
  st.pending_episode = -1;
  return st;
}

TEST(TrainState, ItsBytesAreFixedAndReadBack) {
  const std::string bytes = curio::encode_train_state(sample_state());
  // Magic, version 3 (little-endian), then the hash's u64 length 4.
  EXPECT_EQ(bytes.substr(0, 20), std::string("CURIOTRN\x03\0\0\0\x04\0\0\0\0\0\0\0", 20));
  EXPECT_EQ(bytes.substr(20, 4), "hash");
  const curio::TrainState back = curio::decode_train_state(bytes, "s.bin");
  EXPECT_EQ(back.episodes_done, 7u);
  EXPECT_EQ(back.best_validation, 0.25);
  EXPECT_EQ(back.best_episode, 5);
  EXPECT_EQ(back.policy_state, std::string("p\0q", 3));
  EXPECT_EQ(back.curves, "episode,reward\n1,0.5\n");
  EXPECT_EQ(back.pending_episode, -1);
  EXPECT_EQ(curio::encode_train_state(back), bytes);
}

TEST(TrainState, AFlippedBitAnotherVersionOrAnotherFileIsRefused) {
  const std::string bytes = curio::encode_train_state(sample_state());
  auto message = [](const std::string& b) {
    try {
      curio::decode_train_state(b, "s.bin");
    } catch (const curio::Error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  std::string flipped = bytes;
  flipped[30] ^= 1;
  EXPECT_NE(message(flipped).find("checksum mismatch"), std::string::npos);
  std::string version = bytes;
  version[8] = 2;
  EXPECT_NE(message(version).find("version 2, this curio reads 3"), std::string::npos);
  EXPECT_NE(message("not a state at all, but long enough to pass the first size check......."
                    "..............")
                .find("not a curio training state"),
            std::string::npos);
}

}  // namespace
