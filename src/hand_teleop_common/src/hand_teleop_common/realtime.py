"""SCHED_FIFO for the control stack (ROS adapter), as a robot PC runs it.

On a loaded machine a SCHED_OTHER node of the graph can be starved for 100+ ms while the rest runs
on: the regulator then finds its input stale and brakes with its stop acceleration, the UR driver
sends stopj, and the simulator falls behind real time. Putting the cell, drivers, regulator and
control nodes under SCHED_FIFO (above everything else on the machine) avoids that. Needs
CAP_SYS_NICE; without it nothing changes and every call reports 0 threads.
"""

import os
import xmlrpc.client

import rosgraph

GRAPH_NODES = (
    'ur5_sim',
    'ur_driver',
    'gripper_driver',
    'publishing_regulator',
    'reaching_node',
    'manipulating_node',
    'grasping_node',
)


def set_fifo(pid, priority):
    """SCHED_FIFO at `priority` (1..99) for every thread of process `pid`; threads it starts later
    inherit it. Returns the number of threads changed (0 without CAP_SYS_NICE)."""
    n = 0
    try:
        tids = os.listdir('/proc/%d/task' % pid)
    except OSError:
        return 0
    for tid in tids:
        try:
            if os.sched_getscheduler(int(tid)) != os.SCHED_FIFO:
                os.sched_setscheduler(int(tid), os.SCHED_FIFO, os.sched_param(priority))
                n += 1
        except OSError:
            pass
    return n


def node_pids(caller, names=GRAPH_NODES):
    """{node name: pid} of the running nodes whose last name component is in `names`, asked from
    the ROS master on behalf of node name `caller`."""
    master = rosgraph.Master(caller)
    pubs, subs, srvs = master.getSystemState()
    nodes = {n for group in (pubs, subs, srvs) for _t, ns in group for n in ns}
    out = {}
    for n in sorted(nodes):
        if n.rsplit('/', 1)[-1] not in names:
            continue
        try:
            code, _msg, pid = xmlrpc.client.ServerProxy(master.lookupNode(n)).getPid(caller)
            if code == 1:
                out[n] = int(pid)
        except Exception:  # a node going down: nothing to prioritise
            continue
    return out


def prioritise_graph(caller, priority=10, names=GRAPH_NODES):
    """SCHED_FIFO for the running graph nodes. Returns {node: threads changed}."""
    return {n: set_fifo(pid, priority) for n, pid in node_pids(caller, names).items()}
