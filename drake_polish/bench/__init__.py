"""`drake-polish bench`: speed and accuracy of the defaults beside a fine reference.

    bench     main_bench (what the command does), the repeats' medians, the README section
    in_turn   the removal map's cost, both runs in one process advanced in turn
    measure   one configuration's clean run and its profiled window, split by system
    report    the Markdown report of a scenario's two runs and the convergence check
    targets   the performance targets over several scenarios

A development tool: builds on drake_polish.runs and drake_polish.views.
"""
