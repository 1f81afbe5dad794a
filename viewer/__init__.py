"""Browser 3D viewer (viser) of mmet_mb runs: playback of a results file and live streaming.

* :class:`viewer.app.ResultsViewer` / :func:`viewer.app.main_view` — a saved results file.
* :class:`viewer.live.LiveViewer` — a simulation while it runs (its ``push`` is the
  ``on_chunk`` callback of ``mmet_mb.simulation.simulate``); :func:`viewer.live.run_live` simulates a built scene while streaming it.
* :mod:`viewer.server` — what both share: the server, its address, serving until Ctrl-C.
"""
