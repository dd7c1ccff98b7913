"""Evaluate a CasADi ``Function`` on NumPy batches without per-element conversions.

A batch of N states is one call of ``f.map(N)`` through CasADi's buffer interface: NumPy
arrays of shape (N, n) in C order have exactly the column-major (n, N) layout the map expects,
so inputs and outputs are handed over as memory views, with no copy and no per-element SWIG
conversion (which otherwise costs more than the dynamics itself).

Compiled mode maps a generated-C kernel over fixed-size chunks (``CHUNK`` states per call,
the last chunk padded), so only one shared object is compiled per function.
"""

from __future__ import annotations

from collections import OrderedDict

import casadi as ca
import numpy as np

from spraybench.models.evaluation.codegen import compile_function
from spraybench.models.exceptions import InputError

CHUNK = 512
_CACHE = 16


def call_columns(fn: ca.Function, args: list[np.ndarray]) -> list[np.ndarray]:
    """Call ``fn`` through the buffer interface with column-major data, no conversions.

    Each input k of shape (r, c) is passed as a C-order NumPy array of shape (c, r) (or (r,)
    when c == 1), which is the same memory; each output of shape (r, c) comes back as a C-order
    array of shape (c, r). For a map/mapaccum over N steps, that is (N, n): one row per step.
    """
    ins = []
    for k, a in enumerate(args):
        arr = np.ascontiguousarray(a, dtype=float)
        if arr.size != fn.nnz_in(k):
            raise InputError(f"{fn.name()}: input {k}",
                             f"needs {fn.nnz_in(k)} numbers, got {arr.size}")
        ins.append(arr)
    outs = [np.empty((fn.size2_out(k), fn.size1_out(k))) for k in range(fn.n_out())]
    run_buffers(fn, ins, outs)
    return outs


def run_buffers(fn: ca.Function, ins: list[np.ndarray], outs: list[np.ndarray]) -> None:
    """Evaluate ``fn`` reading ``ins`` and writing ``outs`` in place (C-contiguous arrays)."""
    buf, trigger = fn.buffer()
    for k, a in enumerate(ins):
        buf.set_arg(k, a.data)
    for k, o in enumerate(outs):
        buf.set_res(k, o.data)
    trigger()
    if buf.ret() != 0:
        raise RuntimeError(f"evaluation of {fn.name()} failed (return code {buf.ret()})")


class BatchEvaluator:
    """Batched NumPy evaluation of one CasADi function.

    Args:
        f: a function whose inputs and outputs are dense (column vectors or matrices).
        compiled: evaluate through generated C code (compiled once, cached on disk).
    """

    def __init__(self, f: ca.Function, *, compiled: bool = False) -> None:
        if not all(f.sparsity_out(k).is_dense() for k in range(f.n_out())):
            ins = f.sx_in() if f.is_a("SXFunction") else f.mx_in()
            outs = f.call(ins)
            f = ca.Function(f.name(), ins, [ca.densify(o) for o in outs],
                            f.name_in(), f.name_out())
        self.f = f
        self.compiled = compiled
        self._vm_maps: OrderedDict[int, ca.Function] = OrderedDict()
        self._chunk_fn: ca.Function | None = None
        self.in_sizes = [f.numel_in(k) for k in range(f.n_in())]
        self.out_shapes = [(f.size1_out(k), f.size2_out(k)) for k in range(f.n_out())]
        for k in range(f.n_in()):
            if not f.sparsity_in(k).is_dense():
                raise InputError(f"{f.name()}: input {k}",
                                 "is sparse; batching needs dense inputs")

    def _vm_map(self, n: int) -> ca.Function:
        fm = self._vm_maps.get(n)
        if fm is None:
            fm = self.f.map(n, "serial")
            self._vm_maps[n] = fm
            if len(self._vm_maps) > _CACHE:
                self._vm_maps.popitem(last=False)
        else:
            self._vm_maps.move_to_end(n)
        return fm

    def _chunk(self) -> ca.Function:
        if self._chunk_fn is None:
            fm = self.f.map(CHUNK, "serial")
            ins = fm.mx_in()
            outs = fm(*ins)
            outs = list(outs) if isinstance(outs, (list, tuple)) else [outs]
            g = ca.Function(f"{self.f.name()}_chunk{CHUNK}", ins, outs,
                            fm.name_in(), fm.name_out())
            self._chunk_fn = compile_function(g)
        return self._chunk_fn

    def __call__(self, *args: np.ndarray) -> list[np.ndarray]:
        """Evaluate on a batch.

        Args:
            *args: one array per input, shape (N, n_k) (or (n_k,), broadcast to all N).

        Returns:
            One array per output: (N, r) for column outputs, (N, r, c) for matrices.
        """
        n = max(np.shape(a)[0] for a in args if np.ndim(a) == 2)
        ins = []
        for a, size in zip(args, self.in_sizes, strict=True):
            arr = np.asarray(a, dtype=float)
            if arr.ndim == 1:
                arr = np.broadcast_to(arr, (n, size))
            ins.append(np.ascontiguousarray(arr))
        outs = [np.empty((n, c, r)) for r, c in self.out_shapes]
        if not self.compiled:
            run_buffers(self._vm_map(n), ins, outs)
        else:
            fn = self._chunk()
            for start in range(0, n, CHUNK):
                stop = min(start + CHUNK, n)
                if stop - start == CHUNK:
                    run_buffers(fn, [a[start:stop] for a in ins], [o[start:stop] for o in outs])
                else:  # pad the last chunk
                    pad_in = [np.zeros((CHUNK, a.shape[1])) for a in ins]
                    for p, a in zip(pad_in, ins, strict=True):
                        p[: stop - start] = a[start:stop]
                    pad_out = [np.empty((CHUNK, *o.shape[1:])) for o in outs]
                    run_buffers(fn, pad_in, pad_out)
                    for o, p in zip(outs, pad_out, strict=True):
                        o[start:stop] = p[: stop - start]
        result = []
        for o, (_, c) in zip(outs, self.out_shapes, strict=True):
            result.append(o[:, 0, :] if c == 1 else o.transpose(0, 2, 1))
        return result
