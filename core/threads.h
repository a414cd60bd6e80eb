#pragma once
/// The one rule for how many worker threads a thread pool gets, for every module that makes one
/// (the ray tracer's tiles and build, compare's rows).

namespace stencilref {

/// The threads a pool asked for `requested` threads gets: one per core TBB may use for 0, and
/// at most that many otherwise. oneTBB never runs more in an arena (its workers are capped at
/// one per core) and prints a "TBB Warning" on stderr when asked for more; asking for what it
/// gives keeps stderr to our one error line and lets the count reported be the count used.
int usableThreads(int requested);

}  // namespace stencilref
