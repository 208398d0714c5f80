"""Offline evaluation of pushlearn's models: the chapter-5 protocols, metrics, the
nearest-neighbour baseline, bag replay and reports (thesis §5.2-5.3)."""
