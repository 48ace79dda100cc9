// The version of this build of omni, as a study journal records it beside every run:
//   <project version>+g<commit>[.dirty.<hash>]   e.g. 0.1.0+g578ca90c1f2e, 0.1.0+g578ca90c1f2e.dirty.1a2b3c4d
//   <project version>+unknown                   when the sources are not in a git work tree
// <commit>: the first 12 hex digits of the last commit that changed the sources the binary is
// built from (CMakeLists.txt cmake idl sim components bringup), so a commit of docs, tests or
// tools leaves it alone; .dirty.<hash>: those sources have uncommitted changes, <hash> the
// first 8 hex digits of the SHA-256 of their diff against that commit and of their untracked
// files, so every different edit gives a different version and the same edit the same one.
// cmake/OmniBuildVersion.cmake writes it on every build (and rewrites it only when it changes).
#pragma once

namespace omni::bringup {

const char* build_version();

}  // namespace omni::bringup
