"""How the symbiont's modules talk: typed messages, the bus, the clock and the event log.

``messages`` holds every message type and its JSON form (and the modules' program flows,
Figs. 5-7); ``bus`` the ``Bus`` protocol and the embedded ``InProcessBus`` with its delivery
rules; ``clock`` virtual and real time; ``log`` the JSON Lines record of a run.
"""
