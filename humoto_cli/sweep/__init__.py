"""Robustness studies: ``kind: sweep`` specs run as many closed-loop simulations on Dask.

:mod:`.spec` reads and validates a sweep spec, :mod:`.plan` expands it into its runs (the
Cartesian product of the parameters, times the Monte-Carlo samples), :mod:`.run` is what a
worker does for one run, :mod:`.table` the Parquet results table, :mod:`.runner` the Dask
driver and :mod:`.plot` the figures of a study.
"""
