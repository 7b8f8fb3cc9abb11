"""What timing, sizing and training code needs of a torch device: waiting for its queued work,
the peak memory a run allocated on it, and whether the CPU has bfloat16 arithmetic."""

from __future__ import annotations

import torch


def synchronize(device) -> None:
    """Wait for the device's queued kernels (a CUDA call returns before its work is done, so a
    timer must wait on both sides of what it times); a no-op on the CPU."""
    if torch.device(device).type == "cuda":
        torch.cuda.synchronize(device)


def peak_memory(device) -> dict:
    """`{"max_memory_allocated_gib": ...}`, the peak GPU memory this process allocated on a
    CUDA device (what a GPU run needs to know before scaling up); `{}` elsewhere."""
    if torch.device(device).type != "cuda":
        return {}
    return {"max_memory_allocated_gib": torch.cuda.max_memory_allocated(device) / 2**30}


def cpu_has_avx512_bf16() -> bool | None:
    """Whether this CPU computes bfloat16 products natively (Linux: /proc/cpuinfo's flags);
    None where that cannot be read. Without it bfloat16 is emulated and slower than float32."""
    try:
        flags = set(open("/proc/cpuinfo").read().split())
    except OSError:
        return None
    return bool(flags & {"avx512_bf16", "amx_bf16"})
