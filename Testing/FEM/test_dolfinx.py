"""DOLFINx (Debian's python3-dolfinx 0.5.2) reads the mesher's output and solves on it.

The nested spheres (label 1 inside label 2) are meshed with --scale 0.001 (mm -> m) into
mesh.xdmf and mesh.msh. The user guide's snippets read them (XDMFFile natively; the .msh through
gmsh.merge + gmshio.model_to_mesh) and solve -div(k grad u) = 1 with k = 1 in label 1, 5 in
label 2 and u = 0 on the facets of tag 2 (the outer boundary of label 2). Checked: the cell and
facet tag counts against the mesher's report, that the boundary condition sits on the outer
boundary only (exterior facets, radius near R2, no interface vertex), and the L2 error against
the piecewise analytic solution u1 = (R1^2 - r^2)/(6 k1) + (R2^2 - R1^2)/(6 k2),
u2 = (R2^2 - r^2)/(6 k2). Measured: 0.078 relative on the 3371 tets of -n 800 (0.044 at -n 2000,
0.038 at -n 4000: the voxel interface bounds it); the bound is 0.10."""
import numpy as np
import ufl
from dolfinx import fem

from fem_testing import R1, R2, make_meshes, run_snippet
from voxeltet_testing import check, finish, work_dir

L2_BOUND = 0.10

folder = work_dir("fem-dolfinx")
counts = make_meshes(folder, ["xdmf", "msh"])

for reader in ("dolfinx-read-xdmf", "dolfinx-read-msh"):
    ns = run_snippet(reader, {}, folder)
    domain, cell_tags, facet_tags = ns["domain"], ns["cell_tags"], ns["facet_tags"]
    cells, cell_counts = np.unique(cell_tags.values, return_counts=True)
    check(dict(zip(cells.tolist(), cell_counts.tolist())) == counts["tets"],
          "%s: cell tags 1, 2 count the tets of the report (%s)" % (reader, counts["tets"]))
    facets, facet_counts = np.unique(facet_tags.values, return_counts=True)
    expected = {2: counts["boundary"], 100002: counts["interface"]}
    check(dict(zip(facets.tolist(), facet_counts.tolist())) == expected,
          "%s: facet tags 2 (boundary_2) and 100002 (interface_1_2) count the report's faces "
          "(%s)" % (reader, expected))
    ns = run_snippet("dolfinx-solve", ns, folder)
    V, uh, dx, k = ns["V"], ns["uh"], ns["dx"], ns["conductivity"]

    # The boundary condition: exterior facets only, on the outer sphere, off the interface.
    tdim = domain.topology.dim
    domain.topology.create_connectivity(tdim - 1, tdim)
    domain.topology.create_connectivity(tdim - 1, 0)
    f2c = domain.topology.connectivity(tdim - 1, tdim)
    f2v = domain.topology.connectivity(tdim - 1, 0)
    outer = facet_tags.indices[facet_tags.values == 2]
    inner = facet_tags.indices[facet_tags.values == 100002]
    check(all(len(f2c.links(f)) == 1 for f in outer), "%s: tag 2 facets are exterior" % reader)
    cell_label = np.zeros(domain.topology.index_map(tdim).size_local, dtype=int)
    cell_label[cell_tags.indices] = cell_tags.values
    check(all(sorted(cell_label[f2c.links(f)].tolist()) == [1, 2] for f in inner),
          "%s: tag 100002 facets are between a label 1 and a label 2 tet" % reader)
    bc_dofs = fem.locate_dofs_topological(V, tdim - 1, outer)
    x = V.tabulate_dof_coordinates()
    radius = np.linalg.norm(x[bc_dofs], axis=1)
    interface_vertices = np.unique(np.concatenate([f2v.links(f) for f in inner]))
    interface_radius = np.linalg.norm(domain.geometry.x[interface_vertices], axis=1)
    check(radius.min() > 0.95 * R2 and radius.max() < 1.05 * R2,
          "%s: the %d boundary condition dofs lie at r in [%.4f, %.4f] m (R2 = %g)"
          % (reader, len(bc_dofs), radius.min(), radius.max(), R2))
    check(radius.min() > interface_radius.max(),
          "%s: no boundary condition dof on the interface (r <= %.4f)"
          % (reader, interface_radius.max()))
    check(np.abs(uh.x.array[bc_dofs]).max() == 0.0, "%s: u = 0 on the boundary" % reader)

    # The L2 error against the analytic solution, per material.
    xc = ufl.SpatialCoordinate(domain)
    r2 = ufl.dot(xc, xc)
    exact = {1: (R1 ** 2 - r2) / (6 * k[1]) + (R2 ** 2 - R1 ** 2) / (6 * k[2]),
             2: (R2 ** 2 - r2) / (6 * k[2])}
    error = sum(fem.assemble_scalar(fem.form((uh - exact[m]) ** 2 * dx(m))) for m in (1, 2))
    norm = sum(fem.assemble_scalar(fem.form(exact[m] ** 2 * dx(m))) for m in (1, 2))
    relative = float(np.sqrt(error / norm))
    check(relative < L2_BOUND, "%s: relative L2 error %.4f < %.2f (%d tets)"
          % (reader, relative, L2_BOUND, sum(counts["tets"].values())))
finish(folder)
