"""drake_polish: adaptive sliding-mode force control for robotic surface treatment, on Drake.

The controller of Solanes et al., "Adaptive Sliding Mode Control for Robotic Surface
Treatment Using Force Feedback", as Drake systems; a simulated Sawyer polishing cell; the
paper's studies as scenario files.
"""

__version__ = "0.1.0"
