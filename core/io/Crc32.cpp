#include "core/io/Crc32.h"

#include <array>
#include <cstring>

#if defined(__GNUC__) && defined(__x86_64__) && !defined(QS_NO_SIMD_CLONES)
#define QS_CRC_PCLMUL 1
#include <immintrin.h>
#endif

namespace qs {
namespace {

using Tables = std::array<std::array<std::uint32_t, 256>, 8>;

constexpr Tables makeTables() {
    Tables t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
        std::uint32_t c = i;
        for (int k = 0; k < 8; ++k) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
        t[0][i] = c;
    }
    // t[k][i]: CRC of byte i followed by k zero bytes, so 8 bytes can be folded at once.
    for (std::uint32_t i = 0; i < 256; ++i)
        for (std::size_t k = 1; k < 8; ++k) t[k][i] = (t[k - 1][i] >> 8) ^ t[0][t[k - 1][i] & 0xFFu];
    return t;
}

constexpr Tables kTables = makeTables();

#ifdef QS_CRC_PCLMUL
/// The CRC register c (not inverted) advanced over the n bytes at p (n >= 64, a multiple of 16)
/// by carry-less multiplication: four 128-bit lanes folded 64 bytes at a time, folded into one,
/// then reduced to 32 bits by Barrett reduction. Same polynomial and bit order as the tables
/// (reflected 0xEDB88320); the constants are x^k mod P for the fold distances (Intel, "Fast CRC
/// Computation for Generic Polynomials Using PCLMULQDQ", 2009; as in Linux's crc32-pclmul):
/// R1 = x^(4*128+32) mod P, R2 = x^(4*128-32), R3 = x^(128+32), R4 = x^(128-32), R5 = x^64,
/// bit-reflected and shifted left by 1; mu = floor(x^64 / P) and P itself, reflected.
__attribute__((always_inline, target("pclmul,sse4.1"))) inline __m128i load(const unsigned char* q) {
    return _mm_loadu_si128(reinterpret_cast<const __m128i*>(q));
}
/// x moved 128 (k = R4R3) or 512 (k = R2R1) bits further: low half times k's low, high times its high.
__attribute__((always_inline, target("pclmul,sse4.1"))) inline __m128i fold(__m128i x, __m128i k) {
    return _mm_xor_si128(_mm_clmulepi64_si128(x, k, 0x00), _mm_clmulepi64_si128(x, k, 0x11));
}

__attribute__((target("pclmul,sse4.1"))) std::uint32_t foldPclmul(std::uint32_t c, const unsigned char* p,
                                                                   std::size_t n) {
    __m128i x1 = _mm_xor_si128(load(p), _mm_cvtsi32_si128(int(c)));
    __m128i x2 = load(p + 16), x3 = load(p + 32), x4 = load(p + 48);
    p += 64;
    n -= 64;
    const __m128i r2r1 = _mm_set_epi64x(0x1c6e41596LL, 0x154442bd4LL);
    while (n >= 64) {
        x1 = _mm_xor_si128(fold(x1, r2r1), load(p));
        x2 = _mm_xor_si128(fold(x2, r2r1), load(p + 16));
        x3 = _mm_xor_si128(fold(x3, r2r1), load(p + 32));
        x4 = _mm_xor_si128(fold(x4, r2r1), load(p + 48));
        p += 64;
        n -= 64;
    }
    const __m128i r4r3 = _mm_set_epi64x(0x0ccaa009eLL, 0x1751997d0LL);
    x1 = _mm_xor_si128(fold(x1, r4r3), x2);
    x1 = _mm_xor_si128(fold(x1, r4r3), x3);
    x1 = _mm_xor_si128(fold(x1, r4r3), x4);
    while (n >= 16) {
        x1 = _mm_xor_si128(fold(x1, r4r3), load(p));
        p += 16;
        n -= 16;
    }
    // 128 -> 64 bits (R4 times the low half, plus the high half), then 64 -> 32 (R5).
    x1 = _mm_xor_si128(_mm_clmulepi64_si128(r4r3, x1, 0x01), _mm_srli_si128(x1, 8));
    const __m128i mask32 = _mm_set_epi32(0, 0, 0, -1);
    const __m128i r5 = _mm_set_epi64x(0, 0x163cd6124LL);
    x1 = _mm_xor_si128(_mm_clmulepi64_si128(_mm_and_si128(x1, mask32), r5, 0x00), _mm_srli_si128(x1, 4));
    // Barrett reduction 64 -> 32 bits.
    const __m128i poly = _mm_set_epi64x(0x1f7011641LL, 0x1db710641LL);
    __m128i t = _mm_clmulepi64_si128(_mm_and_si128(x1, mask32), poly, 0x10);
    t = _mm_clmulepi64_si128(_mm_and_si128(t, mask32), poly, 0x00);
    return std::uint32_t(_mm_extract_epi32(_mm_xor_si128(x1, t), 1));
}

bool havePclmul() noexcept {
    static const bool ok = __builtin_cpu_supports("pclmul") && __builtin_cpu_supports("sse4.1");
    return ok;
}
#endif

}  // namespace

std::uint32_t crc32(const void* data, std::size_t n, std::uint32_t crc) noexcept {
    const auto* p = static_cast<const unsigned char*>(data);
    std::uint32_t c = ~crc;
#ifdef QS_CRC_PCLMUL
    if (n >= 64 && havePclmul()) {
        const std::size_t m = n & ~std::size_t(15);
        c = foldPclmul(c, p, m);
        p += m;
        n -= m;
    }
#endif
    // Align to 8 bytes is not needed for correctness (memcpy loads); it only helps some CPUs.
    while (n >= 8) {
        std::uint32_t lo;
        std::uint32_t hi;
        std::memcpy(&lo, p, 4);
        std::memcpy(&hi, p + 4, 4);
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
        lo = __builtin_bswap32(lo);
        hi = __builtin_bswap32(hi);
#endif
        lo ^= c;
        c = kTables[7][lo & 0xFFu] ^ kTables[6][(lo >> 8) & 0xFFu] ^ kTables[5][(lo >> 16) & 0xFFu] ^
            kTables[4][lo >> 24] ^ kTables[3][hi & 0xFFu] ^ kTables[2][(hi >> 8) & 0xFFu] ^
            kTables[1][(hi >> 16) & 0xFFu] ^ kTables[0][hi >> 24];
        p += 8;
        n -= 8;
    }
    while (n--) c = (c >> 8) ^ kTables[0][(c ^ *p++) & 0xFFu];
    return ~c;
}

}  // namespace qs
