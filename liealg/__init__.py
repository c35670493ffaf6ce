"""liealg: Lie brackets, filtrations, the chained group and its endpoint map, for driftless systems.

The engine of chained-nmpc: pure functions over plain data (sympy column vectors over coordinate
symbols, tuples of exact numbers).  It never prints and never parses command lines.
"""
