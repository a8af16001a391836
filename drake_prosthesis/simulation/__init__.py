"""One simulation: a typed scenario, the station that builds it, one function that runs it.

``scenario`` (the YAML schema), ``station`` (plant, hand, sensors), ``scripted`` and
``episode`` (the two diagram variants), ``run`` (``run_scenario``: the one entry and advance
loop), ``convergence`` (outcomes at several steps).
"""
