"""The master's observers (libcosim's observer role: include/cosim/observer/): told when a run is
initialised, after every step and when it ends; they read the units, never change them.

observer.py the base and its hooks; recorder.py the CSV and its sidecar; links.py the DCP links'
counters; timing.py each unit's doStep time; progress.py the progress bar; real_time.py the pacing's
statistics.
"""
