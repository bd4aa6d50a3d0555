#include "core/sha256.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "test_support.h"

namespace spine {
namespace {

// FIPS 180-4 example messages (NIST CSRC "SHA256.pdf" and "SHA2_Additional").
TEST(Sha256, MatchesTheNistExamples) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(Sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  // 55 and 56 bytes: the padding's length field fits the block, or not.
  EXPECT_NE(Sha256Hex(std::string(55, 'x')), Sha256Hex(std::string(56, 'x')));
}

TEST(Sha256, OfAFileEqualsSha256sums) {
  const std::string path = testing::ExamplePatientDir() + "/patient.json";
  const std::string digest = testing::Sha256sumOf(path);
  ASSERT_EQ(digest.size(), 64u);
  EXPECT_EQ(Sha256OfFile(path), digest);
}

}  // namespace
}  // namespace spine
