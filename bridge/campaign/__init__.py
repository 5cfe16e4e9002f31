"""Fault campaigns: thousands of runs of the in-process closed loop over fault axes, on a
local process pool or a Dask cluster, with detection statistics and a report.

- :mod:`~bridge.campaign.plan`: the campaign file, checked, and the runs it stands for;
- :mod:`~bridge.campaign.runner`: one run on a worker;
- :mod:`~bridge.flight.run_metrics`: a run's figures, frame by frame;
- :mod:`~bridge.campaign.driver`: engines, retries, resume;
- :mod:`~bridge.campaign.store`: the campaign directory (journal, Parquet parts, series);
- :mod:`~bridge.campaign.report`: report.md / report.html and their figures;
- :mod:`~bridge.campaign.progress`: the progress bar.

The reference is ``docs/campaigns.md``.
"""
