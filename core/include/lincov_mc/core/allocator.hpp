#pragma once

/// @file
/// Process-wide allocator setting for the executables (the command-line tool, the benchmarks).

namespace lincov_mc::core {

/// Keeps freed heap memory in the process instead of handing it back to the kernel at every free.
/// glibc's default trims the top of the heap whenever more than 128 KiB is free there, and the
/// engines' per-step temporaries are of that size (a 126×126 covariance is 124 KiB): each step
/// then faults fresh pages in again. Measured on one Example A LinCov run (shared machine):
/// 154 000 page faults and 2.9 s of system time beside 3.3 s of user time; with this, 3 400
/// faults and 0.05 s of system time (docs/lincov.md "Cost"). Results are unchanged (only where
/// memory comes from). Call once at the start of main(); does nothing on other C libraries.
void keep_freed_memory();

}  // namespace lincov_mc::core
