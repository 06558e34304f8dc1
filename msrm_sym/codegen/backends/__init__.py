"""The printers of generated C beyond CasADi's own: straight-line C with the discarded branches
of ``if_else`` skipped (``straight_line``), as one value per local (``predicated``, the fused
engine's chunks) or one vector of plants per local (``lanes``, the batched studies), the
simulation C's own sin, cos and tanh (``sincos``, ``tanh``, and ``polynomial``, the text pass
that puts them into CasADi's C), and the split of CasADi's large functions into files of
their own (``split``)."""
