"""The compiled CPU kernel of the lexicographic DP (``lex_dp.c``), built on first use.

On CPU the DP's backward pass is T dependent steps of a few small tensor ops each; at T = 1242 the
per-op overhead of torch (~3 us) dominates, so the same recursion runs as one plain-C loop instead
(no Python or torch headers: compiling takes well under a second). The shared library is cached under
``$LC_ACTIVE_CACHE`` (default ``~/.cache/lc_active``), keyed by the source, compiler flags and machine.

Without a C compiler (or with ``LC_ACTIVE_NATIVE=0``) ``kernel()`` returns None and the planners use the
TorchScript recursion, which gives identical plans; CUDA tensors always use the TorchScript recursion.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import platform
import subprocess
import tempfile
import warnings
from functools import lru_cache
from pathlib import Path

import torch

__all__ = ["kernel", "enabled", "backward", "trace"]

_SOURCE = Path(__file__).with_name("lex_dp.c")
_FLAGS = ["-O3", "-march=native", "-shared", "-fPIC", "-std=c99"]
_I64, _PTR = ctypes.c_int64, ctypes.c_void_p


def enabled() -> bool:
    """Whether the native kernel may be used (``LC_ACTIVE_NATIVE`` is not ``0``)."""
    return os.environ.get("LC_ACTIVE_NATIVE", "1") != "0"


def _cache_dir() -> Path:
    return Path(os.environ.get("LC_ACTIVE_CACHE", Path.home() / ".cache" / "lc_active"))


def _build(target: Path, compiler: str) -> None:
    """Compile ``lex_dp.c`` into ``target``, atomically (concurrent DDP ranks may build at once)."""
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(suffix=".so", dir=target.parent)
    os.close(fd)
    try:
        subprocess.run([compiler, *_FLAGS, str(_SOURCE), "-o", tmp, "-lm"], check=True, capture_output=True, text=True)
        os.replace(tmp, target)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


@lru_cache(maxsize=1)
def _load() -> ctypes.CDLL | None:
    compiler = os.environ.get("CC", "cc")
    # -march=native: the library must not travel to another CPU, hence the host in the key
    key = _SOURCE.read_bytes() + " ".join([compiler, *_FLAGS, platform.machine(), platform.node()]).encode()
    name = f"lex_dp_{hashlib.sha256(key).hexdigest()[:16]}.so"
    lib, error = None, None
    for folder in (_cache_dir(), Path(tempfile.gettempdir()) / "lc_active"):  # the second if the first is read-only
        target = folder / name
        try:
            if not target.exists():
                _build(target, compiler)
            lib = ctypes.CDLL(str(target))
            break
        except subprocess.CalledProcessError as err:  # the compiler ran and failed: no point in retrying
            error = err.stderr.strip()
            break
        except OSError as err:
            error = err
    if lib is None:
        warnings.warn(f"lc_active: could not build the native DP kernel ({error}); using the TorchScript DP "
                      "(identical plans, slower on CPU). Install a C compiler or set CC to enable it.", stacklevel=3)
        return None
    lib.lex_dp_backward.argtypes = [_I64] * 4 + [_PTR] * 9
    lib.lex_dp_backward.restype = None
    lib.lex_dp_trace.argtypes = [_I64] * 3 + [_PTR] * 4
    lib.lex_dp_trace.restype = None
    return lib


def kernel() -> ctypes.CDLL | None:
    """The loaded kernel library, or None when disabled or not buildable (warned once)."""
    return _load() if enabled() else None


def _ptr(t: torch.Tensor | None, dtype: torch.dtype):
    if t is None:
        return None
    if t.dtype != dtype or t.device.type != "cpu" or not t.is_contiguous():
        raise ValueError(f"native DP: expected a contiguous CPU {dtype} tensor, got {t.dtype} on {t.device}")
    return t.data_ptr()


def backward(lib, keys: torch.Tensor, first: torch.Tensor, offset: torch.Tensor, edge: torch.Tensor,
             rewards: torch.Tensor, src: torch.Tensor | None = None, own: torch.Tensor | None = None) -> torch.Tensor:
    """Backward pass in place on ``keys`` (S+1, B) float64 (rows < S: keys of the last layer on entry,
    of layer 0 on exit; row S: -inf).

    Args: first (L1, S) long, offset (L1 S + 1,) long and edge (E,) float32 (the edges in compressed rows),
    rewards (L', R, B) float64 with L' >= L1 or L' = 1 (one table for every layer), src / own (L1, S)
    long / float64 or None (see ``lex_dp.c``).
    Returns: slots (L1, S, B) int16, the arg-max window slot of every state.
    """
    L1, S = first.shape
    B = keys.shape[1]
    layer_stride = 0 if rewards.shape[0] == 1 else rewards.shape[1] * B
    slots = torch.empty(L1, S, B, dtype=torch.int16)
    scratch = torch.empty_like(keys)
    lib.lex_dp_backward(L1, S, B, layer_stride, _ptr(keys, torch.float64), _ptr(scratch, torch.float64),
                        _ptr(first, torch.long), _ptr(offset, torch.long), _ptr(edge, torch.float32),
                        _ptr(rewards, torch.float64), _ptr(src, torch.long), _ptr(own, torch.float64),
                        _ptr(slots, torch.int16))
    return slots


def trace(lib, first: torch.Tensor, slots: torch.Tensor, start: torch.Tensor) -> torch.Tensor:
    """States (B, L1 + 1) long along the arg-max slots (L1, S, B) from ``start`` (B,) long."""
    L1, S, B = slots.shape
    path = torch.empty(B, L1 + 1, dtype=torch.long)
    start = start.contiguous()
    lib.lex_dp_trace(L1, S, B, _ptr(first, torch.long), _ptr(slots, torch.int16), _ptr(start, torch.long), _ptr(path, torch.long))
    return path
