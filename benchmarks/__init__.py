"""Speed and scale benchmarks of mhvlib; run ``python -m benchmarks`` (see ``run.py``)."""
