"""The experiment layer: what runs the Drake systems and turns runs into results.

    scenarios.py       scenario files of every kind (polishing, dc_motor): read, typed, checked
    run.py             one scenario: build, simulate, collect, write its results folder
    sweep.py           grids of scenario variants on Dask, resumable
    bench.py           speed and accuracy of the defaults beside a fine reference
    metrics.py, plots.py, recording.py, report.py   what a run's folder holds
    dc_motor_study.py  Section 5's DC-motor comparison of the gain laws

It builds on drake_polish.core (the maths) and the Drake systems (systems/, station.py,
controller.py, diagram.py); nothing below imports from here.
"""
