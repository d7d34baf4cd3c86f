"""
Tools that are not nodes: the demo, the paper's experiments, benches and plotting.

Run with ``python -m mpc_walking.tools.<name>``; none is installed as a node executable.
"""
