"""``gcpo plot``: the paper's figures from the project's own run directories.

Each kind reads what a stage wrote (``evaluate`` traces, ``train`` metrics, ``compare-sims``
curves, ``fit-actuator`` validation torques), draws with the project's style
(``gcpo.mplstyle``) and writes PNG and/or PDF with a JSON beside it naming the source run
directories and the numbers plotted.
"""
