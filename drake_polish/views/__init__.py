"""Views of results folders: figures, tables and pages, read from what a run wrote.

    plots            a polishing run's figures, laid out like the paper's Figs. 6, 8, 10-12
    comparison       the main job's comparison table of the force laws (comparison.md)
    pages            one-page HTML views of a run, a sweep, a tuning study, the main job:
                     run_page, sweep_page, study_page, comparison_page, and what they share
                     (html, markdown)
    page_assets      the pages' CSS and JavaScript
    tif_plot         `drake-polish tif`'s figure: footprint, profile, ripple against spacing
    dwell_plots      a dwell plan's figures: the press along the path, planned and achieved;
                     target, predicted, simulated and residual maps

Every metric is named, with its unit and format, by drake_polish.results.catalogue.
Builds on drake_polish.results; imports nothing that runs a simulation.
"""
