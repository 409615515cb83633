"""Client-server: this test starts a pvserver on 127.0.0.1 (a free port), connects to it,
loads the plugin on the server, runs the chain there, fetches the result to the client,
checks it, and stops the server (always, also when a check fails)."""
import os
import subprocess
import sys
import time

from voxeltet_testing import (check, finish, free_port, make_volume, plugin_namespace,
                              plugin_path, work_dir)
from voxeltet_chain import check_clustering, check_mesh, proxies_in, run_chain

folder = work_dir("client-server")
volume = make_volume("two-materials", 24, os.path.join(folder, "two-materials-24.vti"))
plugin = plugin_path()
port = free_port()
log_path = os.path.join(folder, "pvserver.log")
log = open(log_path, "w")
# --timeout (minutes): the server ends itself even if this test were killed before stop_server.
server = subprocess.Popen(["pvserver", "--server-port=%d" % port, "--hostname=127.0.0.1",
                           "--timeout=5"],
                          stdout=log, stderr=subprocess.STDOUT, start_new_session=True)


def stop_server():
    # pvserver 5.11 keeps running after the Python client's Disconnect (the session stays
    # referenced in pvpython): stop it here.
    if server.poll() is None:
        server.terminate()
        try:
            server.wait(timeout=10)
        except subprocess.TimeoutExpired:
            server.kill()
            server.wait(timeout=10)
    log.close()


try:
    # Wait for "Accepting connection(s)" rather than sleeping a fixed time.
    deadline = time.time() + 30
    while time.time() < deadline and server.poll() is None:
        with open(log_path) as f:
            if "Accepting connection" in f.read():
                break
        time.sleep(0.2)
    check(server.poll() is None, "pvserver is running on port %d" % port)

    from paraview import servermanager, simple
    connection = simple.Connect("127.0.0.1", port)
    check(connection is not None and connection.IsRemote(), "the client is connected")
    ns = plugin_namespace()
    simple.LoadPlugin(plugin, remote=True, ns=ns)
    check("DiscreteCVDClustering" in proxies_in(ns), "the server's plugin defines the filters")

    N = 200
    last, clustering, made = run_chain(ns, simple, volume, N)
    check_clustering(simple, clustering, N)
    # The computation ran on the server: fetch what it made to the client.
    data = servermanager.Fetch(last)
    check(data is not None and data.GetNumberOfPoints() > 0,
          "fetched %s with %d points" % (data.GetClassName(), data.GetNumberOfPoints()))
    if "CVDDualTetrahedralizer" in proxies_in(ns):
        check_mesh(data, [1, 2])
    else:
        ids = data.GetPointData().GetArray("ClusterId")
        check(ids is not None and ids.GetRange()[1] == N - 1, "the fetched image has ClusterId")
    simple.Disconnect()
finally:
    stop_server()
check(server.poll() is not None, "pvserver stopped (exit %s)" % server.returncode)
finish(folder)
