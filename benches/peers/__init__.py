"""Independent peers of ppr for benches/compare.py (scipy, numba) and shared helpers."""
