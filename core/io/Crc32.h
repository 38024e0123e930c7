#pragma once
/// \file Crc32.h
/// CRC-32 (ISO-HDLC / zlib / PNG polynomial 0xEDB88320, reflected, init and xor-out 0xFFFFFFFF),
/// so that the .qscan journal can be checksummed at full scanning rate: from 64 bytes on x86-64
/// CPUs with PCLMULQDQ by carry-less multiplication folding (Intel, Gopal et al. 2009; ~10 GB/s
/// here), otherwise and for the tail table driven with slicing-by-8 (Kounavis & Berry 2005;
/// ~1.4 GB/s). Both give the same values. crc32("123456789") == 0xCBF43926.

#include <cstddef>
#include <cstdint>

namespace qs {

/// CRC-32 of n bytes at data. To checksum a stream in pieces, pass the previous result as crc:
/// crc32(b, nb, crc32(a, na)) == crc32 of a followed by b. crc32(nullptr, 0) == 0.
std::uint32_t crc32(const void* data, std::size_t n, std::uint32_t crc = 0) noexcept;

}  // namespace qs
