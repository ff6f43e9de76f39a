"""Tools for plant-quality engineers: check vans off the line against the calibrated plant.

    from driftdoe.quality import check_vehicles, read_alignments
"""

from driftdoe.quality.check import check_vehicles, read_alignments

__all__ = ["check_vehicles", "read_alignments"]
