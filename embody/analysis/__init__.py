"""Analysis of run directories: energy, gait, limit cycles, slopes, human comparison, and the report.

Every module here is a set of pure functions from trajectories (numpy arrays) to numbers or matplotlib
figures; only `rundata` reads files and only `report` writes them.
"""
