// The peak resident memory of a process, as the CLI's stage lines and the benchmarks report it.
#pragma once

namespace voxeltet
{
/// VmHWM (peak resident memory) of this process (/proc/self/status), KiB; 0 if unavailable.
long PeakMemoryKiB();
/// VmHWM of another live process (/proc/<pid>/status), KiB; 0 if unavailable (or a zombie).
/// Not wait4's ru_maxrss: after fork + exec that also counts the parent's pages at the fork.
long PeakMemoryKiBOf(int pid);
} // namespace voxeltet
