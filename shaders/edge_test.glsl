// The edge test of the enhancement pass, shared by its separate and fused
// forms: a pixel against its four neighbours, in the order +x, -x, +y, -y
// (each clamped to the image by the caller). The includer's push block `pc`
// has id_edges, normal_threshold, depth_threshold and ortho_distance.
//
// An edge between two pixels is drawn on the nearer one (larger w), so
// silhouettes are one pixel wide and sit on the object.
float edge_test(uint id, vec3 n, float w, uint ids[4], vec3 normals[4], float ws[4]) {
    float e = 0.0;
    for (int k = 0; k < 4; k++) {
        if (ids[k] != id) {
            if (pc.id_edges != 0u && w >= ws[k]) {
                e = 1.0;
            }
        } else if (id != 0u) {
            if (1.0 - dot(n, normals[k]) > pc.normal_threshold) {
                e = 1.0;
            }
        }
    }
    // Second differences of w = 1 / distance vanish on every plane, so
    // tilted flat faces never make depth edges, whatever their depth range.
    if (id != 0u) {
        float lap_x = abs(ws[1] + ws[0] - 2.0 * w);
        float lap_y = abs(ws[3] + ws[2] - 2.0 * w);
        if (max(lap_x, lap_y) > pc.depth_threshold * edge_reference(w, pc.ortho_distance)) {
            e = 1.0;
        }
    }
    return e;
}
