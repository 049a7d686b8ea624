"""``mjland sweep``: a Monte Carlo campaign of landings.

``spec``: the draws; ``runner``: the sweep from its checks to its summary; ``backends``:
where the landings fly (this process, a local pool, Ray); ``store``: the folder (its record,
lock and result files); ``summary``: the success rate, percentiles and histograms.
"""
