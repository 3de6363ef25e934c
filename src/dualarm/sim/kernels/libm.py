"""C math functions numba does not expose: ``sincos`` (one call for both, glibc).

glibc's sincos computes sin and cos with the code of sin() and cos(), so its results are those
of ``math.sin`` and ``math.cos`` bit for bit (checked on 3e5 arguments), at about the cost of one.
"""

from __future__ import annotations

from llvmlite import ir
from numba.core import cgutils, types
from numba.extending import intrinsic


@intrinsic
def sincos(typingctx, x):
    """(sin x, cos x) by one call of the C library's sincos."""
    sig = types.UniTuple(types.float64, 2)(types.float64)

    def codegen(context, builder, signature, args):
        dbl = ir.DoubleType()
        fnty = ir.FunctionType(ir.VoidType(), [dbl, dbl.as_pointer(), dbl.as_pointer()])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "sincos")
        s = cgutils.alloca_once(builder, dbl)
        c = cgutils.alloca_once(builder, dbl)
        builder.call(fn, [args[0], s, c])
        out = [builder.load(s), builder.load(c)]
        return context.make_tuple(builder, signature.return_type, out)

    return sig, codegen
