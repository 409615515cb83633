"""The VoxelTet chain through paraview.simple, shared by the pvpython, client-server and GUI
tests. `ns` is the namespace LoadPlugin(..., ns=ns) filled with the plugin's proxy functions.
"""
from voxeltet_testing import STAGES, check


def function_name(xml_name):
    """The paraview.simple function of a filter proxy: its label made a valid name
    ("VoxelTet Discrete CVD Clustering" -> VoxelTetDiscreteCVDClustering); None if the loaded
    plugins do not define the proxy."""
    import paraview
    from paraview import servermanager
    pxm = servermanager.ProxyManager().SMProxyManager
    prototype = pxm.GetPrototypeProxy("filters", xml_name)
    if prototype is None:
        return None
    return paraview.make_name_valid(prototype.GetXMLLabel() or xml_name)


def proxies_in(ns):
    """The proxy (XML) names of the four stages that the loaded plugin defines and put into ns
    as functions, in chain order."""
    return [proxy for _, proxy in STAGES if function_name(proxy) in ns]


def create(ns, xml_name, **properties):
    """Creates the filter proxy xml_name through its paraview.simple function."""
    return ns[function_name(xml_name)](**properties)


def run_chain(ns, simple, volume_path, clusters):
    """Reader -> density -> clustering -> dual -> optimizer. Returns (the last proxy, the clustering proxy, the list of stage proxies)."""
    stages = proxies_in(ns)
    check(all(name in stages for _, name in STAGES), "the plugin defines the four stages",
          "it has: %s" % stages)
    reader = simple.XMLImageDataReader(FileName=[volume_path])
    reader.PointArrayStatus = ["Labels"]
    density = create(ns, "VoxelMedialAxisDensity", Input=reader)
    clustering = create(ns, "DiscreteCVDClustering", Input=density)
    clustering.SetPropertyWithName("LabelArray", ["POINTS", "Labels"])
    clustering.NumberOfClusters = clusters
    clustering.Seed = 3
    dual = create(ns, "CVDDualTetrahedralizer", Input=OutputPortOf(clustering, 0))
    # The clustered image (it keeps the labels) for the boundary enhancement, as the CLI and
    # the VoxelTet Mesher connect it.
    last = create(ns, "TetFlipOptimizer", Input=dual, Image=clustering)
    last.UpdatePipeline()
    return last, clustering, [density, clustering, dual, last]


def OutputPortOf(proxy, port):
    """proxy's output port `port`, as an Input value."""
    from paraview import servermanager
    return servermanager.OutputPort(proxy, port)


def check_clustering(simple, clustering, clusters):
    """The clustering proxy made `clusters` sites and a ClusterId array (data information only:
    no fetch needed)."""
    info = clustering.GetDataInformation(0)
    arrays = clustering.PointData.keys() + clustering.CellData.keys()
    check("ClusterId" in arrays, "the clustered image has ClusterId (arrays: %s)" % arrays)
    ids = clustering.PointData["ClusterId"] if "ClusterId" in clustering.PointData.keys() \
        else clustering.CellData["ClusterId"]
    low, high = ids.GetRange(0)
    check(low == -1 or low == 0, "ClusterId starts at -1 (outside) or 0 (%g)" % low)
    check(high == clusters - 1, "ClusterId ends at N - 1 = %d (%g)" % (clusters - 1, high))
    sites = clustering.GetDataInformation(1).GetNumberOfPoints()
    check(sites == clusters, "the sites port has N = %d points (%d)" % (clusters, sites))
    return info


def check_mesh(grid, expected_labels):
    """A fetched tet mesh: only tets, MaterialId present with the expected labels."""
    from voxeltet_testing import count_tets, cell_array_range
    tets, only_tets = count_tets(grid)
    check(tets > 0 and only_tets, "the mesh has %d cells, all tets" % tets)
    material = grid.GetCellData().GetArray("MaterialId")
    check(material is not None, "the mesh has a MaterialId cell array")
    labels = sorted({int(material.GetTuple1(i)) for i in range(material.GetNumberOfTuples())})
    check(labels == expected_labels, "MaterialId values %s == %s" % (labels, expected_labels))
    return tets
