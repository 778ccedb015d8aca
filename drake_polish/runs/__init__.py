"""Running scenarios: one run, several runs, and what a worker runs.

    run             one scenario: build, simulate, collect, write its results folder
    viewer          the run's Meshcat: its server thread never takes Ctrl-C, the recording
                    handed over and the finished run held, a failed viewer a warning
    abort           the logged values behind a supervisor's abort, for its reason
    batch           several scenarios into their folders (in this process or on workers)
    executor        the Dask executor every multi-run command shares
    worker          what a Dask worker runs for one run (plain data in, files out)
    path_report     a planned path's run in numbers and in a figure
    removal_report  what the surface got: the removal map, its metrics and figures
    dwell           a scenario's dwell plan (process.plan) in closed loop: plan, simulate,
                    measure, correct, every iteration's run folder kept
    tif             `drake-polish tif`: the tool's footprint from a simulated stroke (and
                    spot), the flattest spacing of parallel passes

Builds on drake_polish.results and drake_polish.views; scenarios are read by
drake_polish.scenario (on drake_polish.config_io).
"""
