"""The rostests' look at the nodes under test: a node's process id by its XML-RPC API (to kill
it, to read its CPU time from /proc, to tell a respawned node from the one before)."""
import xmlrpc.client

import rosgraph
import rospy


def node_pid(name):
    """PID of the running ROS node ``name``, None when it does not answer (killed, not up)."""
    caller = rospy.get_name()
    try:
        uri = rosgraph.Master(caller).lookupNode(name)
        code, _, pid = xmlrpc.client.ServerProxy(uri).getPid(caller)
        return pid if code == 1 else None
    except (OSError, rosgraph.MasterError, xmlrpc.client.Error):
        return None
