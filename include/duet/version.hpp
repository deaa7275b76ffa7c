#pragma once

/// @file
/// @brief duet's version, the single source CMake reads.

#define DUET_VERSION_MAJOR 0  ///< major version: breaking changes
#define DUET_VERSION_MINOR 1  ///< minor version: additions
#define DUET_VERSION_PATCH 0  ///< patch version: fixes
