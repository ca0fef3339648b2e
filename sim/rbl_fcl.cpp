// FCL adapter behind rbl_fcl.h: BVH triangle meshes, box distance and collision, swept boxes.
#include "rbl_fcl.h"

#include <exception>
#include <memory>
#include <vector>

#include <fcl/fcl.h>

struct rbl_fcl_mesh {
    std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> model;
    std::unique_ptr<fcl::CollisionObjectd> object; /* built once: its AABB covers the whole mesh */
};

static fcl::Transform3d pose(const double R[9], const double t[3]) {
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    fcl::Matrix3d m;
    m << R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7], R[8];
    tf.linear() = m;
    tf.translation() = fcl::Vector3d(t[0], t[1], t[2]);
    return tf;
}

extern "C" rbl_fcl_mesh *rbl_fcl_mesh_create(const double *v, size_t nv, const int *tri, size_t nt) {
    try {
        auto mesh = new rbl_fcl_mesh();
        mesh->model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
        std::vector<fcl::Vector3d> pts(nv);
        for (size_t i = 0; i < nv; ++i) pts[i] = fcl::Vector3d(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
        std::vector<fcl::Triangle> tris(nt);
        for (size_t i = 0; i < nt; ++i)
            tris[i] = fcl::Triangle((size_t)tri[3 * i], (size_t)tri[3 * i + 1], (size_t)tri[3 * i + 2]);
        mesh->model->beginModel();
        mesh->model->addSubModel(pts, tris);
        mesh->model->endModel();
        mesh->object.reset(new fcl::CollisionObjectd(mesh->model, fcl::Transform3d::Identity()));
        return mesh;
    } catch (...) {
        return nullptr;
    }
}

extern "C" void rbl_fcl_mesh_destroy(rbl_fcl_mesh *mesh) { delete mesh; }

extern "C" int rbl_fcl_box_distance(const rbl_fcl_mesh *mesh, const double size[3], const double R[9],
                                    const double t[3], double *distance, int *collide) {
    try {
        auto box = std::make_shared<fcl::Boxd>(size[0], size[1], size[2]);
        fcl::CollisionObjectd ob(box, pose(R, t));
        const fcl::CollisionObjectd *om = mesh->object.get();
        fcl::CollisionRequestd creq;
        fcl::CollisionResultd cres;
        fcl::collide(&ob, om, creq, cres);
        *collide = cres.isCollision() ? 1 : 0;
        if (*collide) {
            *distance = 0.0;
            return 0;
        }
        fcl::DistanceRequestd dreq;
        fcl::DistanceResultd dres;
        fcl::distance(&ob, om, dreq, dres);
        *distance = dres.min_distance;
        return 0;
    } catch (...) {
        return -1;
    }
}

/* The sweep as discrete collision tests at poses between the two ends (translation linear, rotation by
 * quaternion slerp), 6 intervals as FCL's naive CCD would take. FCL 0.7's continuousCollide on a BVH model
 * refits that model's bounding volumes as it goes (its "Jacobi transform" warnings), which degraded every
 * later query on the same walls: an optimiser's second boundary check took 7 s instead of 0.1 s. That refit
 * (OBB fitting of the moved model inside continuousCollideNaive) also read uninitialised memory: valgrind
 * counted 652 711 errors on a 2-iteration optimisation of Mugello and 369 012 on a check along its wall; the
 * discrete tests read none (tests/memcheck.sh, 0 errors). */
extern "C" int rbl_fcl_box_sweep(const rbl_fcl_mesh *mesh, const double size[3], const double R0[9],
                                 const double t0[3], const double R1[9], const double t1[3], int *collide,
                                 double *toc) {
    try {
        const int steps = 6;
        fcl::Transform3d a = pose(R0, t0), b = pose(R1, t1);
        fcl::Quaterniond qa(a.linear()), qb(b.linear());
        auto box = std::make_shared<fcl::Boxd>(size[0], size[1], size[2]);
        *collide = 0;
        *toc = 1.0;
        for (int k = 0; k <= steps; ++k) {
            double u = (double)k / steps;
            fcl::Transform3d tf = fcl::Transform3d::Identity();
            tf.linear() = qa.slerp(u, qb).toRotationMatrix();
            tf.translation() = (1.0 - u) * a.translation() + u * b.translation();
            fcl::CollisionObjectd ob(box, tf);
            fcl::CollisionRequestd req;
            fcl::CollisionResultd res;
            fcl::collide(&ob, mesh->object.get(), req, res);
            if (res.isCollision()) {
                *collide = 1;
                *toc = u;
                break;
            }
        }
        return 0;
    } catch (...) {
        return -1;
    }
}
