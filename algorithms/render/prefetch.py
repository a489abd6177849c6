"""A cache hint for numba kernels: `prefetch_row(a, i)` asks the CPU to start loading row i of a
2-D array (element i of a 1-D one) into the cache, and returns nothing.

The hint has no effect on any value (LLVM's llvm.prefetch), only on when the memory arrives. It
pays where a loop reads table rows in an order the hardware prefetcher cannot follow: the
renderer visits the active triangles' table rows in ascending but gapped order, and the set-up
writes them at the triangles' y-bucket positions, scattered; without the hint for the row a few
iterations ahead, those accesses wait on the last-level cache. Callers pass an index inside
the array: the address is then always one of the array's own bytes.
"""
from __future__ import annotations

from llvmlite import ir
from numba.core import cgutils, types
from numba.core.errors import TypingError
from numba.extending import intrinsic

_I8P = ir.IntType(8).as_pointer()
_I32 = ir.IntType(32)


@intrinsic
def prefetch_row(typingctx, arr, i):
    """Prefetch (for reading, into all cache levels) element i of a 1-D array, or row i of a 2-D
    one: its first and last byte when C-contiguous, else its first element (i in range)."""
    if not (isinstance(arr, types.Array) and arr.ndim in (1, 2) and isinstance(i, types.Integer)):
        raise TypingError("prefetch_row(a, i): a 1-D or 2-D array and an integer index")
    sig = types.void(arr, i)

    def codegen(context, builder, signature, args):
        aryty = signature.args[0]
        ary = context.make_array(aryty)(context, builder, args[0])
        idx = context.cast(builder, args[1], signature.args[1], types.intp)
        row_bytes = builder.extract_value(ary.strides, 0)
        start = builder.add(builder.ptrtoint(ary.data, cgutils.intp_t), builder.mul(idx, row_bytes))
        fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(ir.VoidType(), [_I8P, _I32, _I32, _I32]),
                                            "llvm.prefetch.p0")
        addrs = [start]
        if aryty.ndim == 2 and aryty.layout == "C":  # a row may straddle two cache lines
            addrs.append(builder.sub(builder.add(start, row_bytes), ir.Constant(cgutils.intp_t, 1)))
        for addr in addrs:
            # (address, read, keep in all levels, data cache)
            builder.call(fn, [builder.inttoptr(addr, _I8P), _I32(0), _I32(3), _I32(1)])
        return context.get_dummy_value()

    return sig, codegen
