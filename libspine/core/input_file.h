#pragma once
// Opening a file given by a user: only a regular file (after symlinks) no
// larger than a limit per kind of file, checked before a byte is read, so a
// FIFO cannot block a tool and /dev/zero cannot fill its memory.

#include <cstdint>
#include <string>

namespace spine {

/// Largest input accepted per kind of file, bytes. Each is about a hundred
/// times the largest file of its kind seen in practice and small enough to
/// hold in memory with the structures built from it.
inline constexpr std::uintmax_t kMiB = std::uintmax_t{1} << 20;
/// patient.json, avatar.json, results read back (the largest are ~100 kB).
inline constexpr std::uintmax_t kMaxJsonFileBytes = 64 * kMiB;
/// CSV tables: reconstructions, markers, manifests (a 10,000-patient
/// manifest is ~1 MB).
inline constexpr std::uintmax_t kMaxTableFileBytes = 64 * kMiB;
/// TRC trials: 512 MiB is ~800,000 frames of 41 markers (an hour at 200 Hz).
inline constexpr std::uintmax_t kMaxTrialFileBytes = 512 * kMiB;
/// C3D trials (binary): 1 GiB is ~1.1 million float frames of 60 markers
/// (3 hours at 100 Hz), or 1.7 hours of 60 markers and 64 analog channels
/// at 1 kHz in integers.
inline constexpr std::uintmax_t kMaxC3dFileBytes = 1024 * kMiB;
/// Meshes (PLY, STL, OBJ): a 10-million-face scan is ~500 MB in binary STL.
inline constexpr std::uintmax_t kMaxMeshFileBytes = 1024 * kMiB;
/// PNG images read back.
inline constexpr std::uintmax_t kMaxImageFileBytes = 256 * kMiB;

/// Throws InputError(path, "", ...) unless `path` names, after resolving
/// symlinks, a regular file of at most `max_bytes`: a missing file, a folder,
/// a FIFO, a socket or a device is named as such, a larger file by its size
/// and the limit (in MiB).
void CheckInputFile(const std::string& path, std::uintmax_t max_bytes);

/// The whole file after CheckInputFile; reads at most `max_bytes` + 1 so a
/// file that grows while it is read is refused too.
/// @throws InputError naming `path` as CheckInputFile, or if it cannot be
/// opened or read.
std::string ReadInputFile(const std::string& path, std::uintmax_t max_bytes);

}  // namespace spine
