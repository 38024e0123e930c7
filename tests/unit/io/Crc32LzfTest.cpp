#include "core/io/Crc32.h"
#include "core/io/Lzf.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>

namespace qs {
namespace {

std::uint32_t bitwiseCrc(const std::string& s) {
    std::uint32_t c = 0xFFFFFFFFu;
    for (unsigned char b : s) {
        c ^= b;
        for (int k = 0; k < 8; ++k) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
    }
    return ~c;
}

std::string pseudoRandom(std::size_t n, std::uint32_t seed) {
    std::string s(n, '\0');
    for (auto& ch : s) {
        seed = seed * 1664525u + 1013904223u;
        ch = char(seed >> 24);
    }
    return s;
}

TEST(Crc32, CheckValueOfTheStandard) {
    EXPECT_EQ(crc32("123456789", 9), 0xCBF43926u);
    EXPECT_EQ(crc32(nullptr, 0), 0u);
}

TEST(Crc32, SlicingBy8MatchesBitwiseReferenceAndChainsAcrossSplits) {
    for (std::size_t n : {1u, 7u, 8u, 9u, 63u, 64u, 1000u, 4099u}) {
        const std::string s = pseudoRandom(n, std::uint32_t(n));
        EXPECT_EQ(crc32(s.data(), s.size()), bitwiseCrc(s)) << n;
        for (std::size_t cut : {std::size_t(0), n / 3, n - 1})
            EXPECT_EQ(crc32(s.data() + cut, n - cut, crc32(s.data(), cut)), bitwiseCrc(s)) << n << " " << cut;
        // Unaligned start.
        EXPECT_EQ(crc32(s.data() + 1, n - 1), bitwiseCrc(s.substr(1)));
    }
}

// The carry-less multiplication path (PCLMULQDQ, from 64 bytes, 16-byte multiples; the rest by
// the tables) against the bitwise reference at every length around its block sizes, at
// unaligned starts, chained from arbitrary splits, and at a journal record's size.
TEST(Crc32, FoldingPathMatchesBitwiseReferenceAtEveryLength) {
    const std::string s = pseudoRandom(70000, 77);
    for (std::size_t n = 0; n <= 300; ++n)
        for (std::size_t off : {std::size_t(0), std::size_t(1), std::size_t(7)}) {
            const std::string part = s.substr(off, n);
            ASSERT_EQ(crc32(part.data(), part.size()), bitwiseCrc(part)) << "n " << n << " offset " << off;
        }
    for (std::size_t n : {std::size_t(24704), std::size_t(65536 + 13), std::size_t(70000)}) {
        const std::string part = s.substr(0, n);
        const std::uint32_t want = bitwiseCrc(part);
        EXPECT_EQ(crc32(part.data(), n), want) << n;
        for (std::size_t cut : {std::size_t(1), std::size_t(63), std::size_t(64), std::size_t(100), n / 2 + 5})
            EXPECT_EQ(crc32(part.data() + cut, n - cut, crc32(part.data(), cut)), want) << n << " cut " << cut;
    }
    const std::string zeros(4096, '\0'), ones(4096, '\xff');
    EXPECT_EQ(crc32(zeros.data(), zeros.size()), bitwiseCrc(zeros));
    EXPECT_EQ(crc32(ones.data(), ones.size()), bitwiseCrc(ones));
}

TEST(Lzf, RoundTripsRandomRepetitiveAndEmptyData) {
    std::string rep;
    for (int i = 0; i < 5000; ++i) rep += "abcabcabd" + std::to_string(i % 17);
    std::string runs(100000, 'x');
    for (const std::string& in : {std::string(), std::string("a"), pseudoRandom(70000, 5), rep, runs}) {
        const std::string c = lzfCompress(in);
        EXPECT_LE(c.size(), in.size() + in.size() / 32 + 1);
        std::string out(in.size(), '\0');
        ASSERT_TRUE(lzfDecompress(c, out.data(), out.size())) << in.size();
        EXPECT_EQ(out, in);
        EXPECT_LE(in.size(), c.size() * kLzfMaxExpansion + 8);
    }
    EXPECT_LT(lzfCompress(runs).size(), runs.size() / 50);
}

TEST(Lzf, RejectsMalformedStreams) {
    char out[64];
    // Back reference before the start of the output.
    EXPECT_FALSE(lzfDecompress(std::string("\x20\x05", 2), out, 3));
    // Literal run longer than the input.
    EXPECT_FALSE(lzfDecompress(std::string("\x05" "ab", 3), out, 6));
    // Output larger than announced.
    EXPECT_FALSE(lzfDecompress(std::string("\x02" "abc", 4), out, 2));
    // Output shorter than announced.
    EXPECT_FALSE(lzfDecompress(std::string("\x02" "abc", 4), out, 10));
    // Missing distance byte.
    EXPECT_FALSE(lzfDecompress(std::string("\x00" "a" "\x20", 3), out, 4));
}

}  // namespace
}  // namespace qs
