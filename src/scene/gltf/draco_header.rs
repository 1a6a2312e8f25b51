//! Pre-flight reader for Draco bitstreams (glTF `KHR_draco_mesh_compression`).
//!
//! Reads the 11-byte Draco header, skips the optional metadata block, and
//! reads the connectivity header of a mesh (sequential or edgebreaker) or the
//! point count of a point cloud. It returns the counts the C++ reference
//! decoder (libdraco 1.5.5, as shipped by Debian 12) will then allocate from,
//! so a caller can refuse absurd counts before handing the buffer to it.
//!
//! The byte layout follows google/draco tag 1.5.5, built with its default
//! options (DRACO_BACKWARDS_COMPATIBILITY on, so streams 1.0 to 2.2 decode):
//!
//! * `PointCloudDecoder::DecodeHeader` reads "DRACO", major u8, minor u8,
//!   encoder_type u8, method u8, flags u16 (little-endian).
//! * `PointCloudDecoder::Decode` checks the version (1 <= major <= 2, and
//!   minor <= 2 for meshes or <= 3 for point clouds when major is 2). If the
//!   version is >= 1.3 and `flags & 0x8000` is set, `MetadataDecoder::
//!   DecodeGeometryMetadata` reads a metadata block. The block has no length
//!   prefix, so this module walks it the same way the decoder does, without
//!   allocating anything (see `skip_geometry_metadata`).
//! * Edgebreaker: `MeshEdgebreakerDecoder::InitializeDecoder` reads one
//!   traversal-type byte (0 standard, 1 predictive, 2 valence).
//! * Then `DecodeConnectivity` / `DecodeGeometryData`:
//!   - sequential mesh: faces and points are fixed u32 before 2.2 and varints
//!     from 2.2 on, followed by one u8 index-coding method;
//!   - edgebreaker: before 2.0 every count is a fixed u32. In 2.0 and 2.1 the
//!     counts are varints and there is still a `num_new_vertices` and an
//!     `encoded_connectivity_size`. From 2.2 on there are varints with neither
//!     of those two fields. The order is: [new_vertices] encoded_vertices
//!     faces attribute_data(u8) symbols split_symbols [connectivity_size].
//!     Then comes the number of topology splits (u32 before 2.0, varint after).
//!     Before 2.2 it sits at `connectivity_size` bytes past the current
//!     position; from 2.2 on it comes right after.
//!   - point cloud (sequential or kd-tree): the point count is an i32.
//!
//! Varints are LEB128, least significant group first. As in
//! `DecodeVarintUnsigned<uint32_t>`, at most 5 bytes are accepted and the
//! value is truncated to 32 bits.
//!
//! Every sanity check that the 1.5.5 decoder applies to these fields is
//! applied here too, and gives an `Err`. So an `Ok` means that the decoder
//! gets past the connectivity header and allocates from exactly these values.

/// Counts declared by a Draco stream. All counts are what the reference
/// decoder will use (after its own 32-bit truncation).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Header {
    pub major: u8,
    pub minor: u8,
    /// 0 point cloud, 1 triangular mesh.
    pub encoder_type: u8,
    /// Mesh: 0 sequential, 1 edgebreaker. Point cloud: 0 sequential, 1 kd-tree.
    pub method: u8,
    pub flags: u16,
    /// Bytes of metadata skipped between the header and the connectivity data
    /// (0 when there is none, or when the flag is set on a stream older than
    /// 1.3, where the decoder ignores it).
    pub metadata_len: u64,
    /// Triangles. For both mesh methods the decoder produces exactly this many
    /// faces, or it fails. 0 for point clouds.
    pub faces: u64,
    /// Sequential mesh and point cloud: the declared point count, which the
    /// decoder uses exactly. Edgebreaker: the declared number of encoded
    /// (position) vertices. The decoded point count can be higher when
    /// attribute seams exist; see `max_points`.
    pub points: u64,
    /// Upper bound on the number of points the decoder can produce.
    /// Sequential and point cloud: `points`. Edgebreaker without attribute
    /// connectivity data (`attribute_data == 0`):
    /// `encoded_vertices + split_symbols`. Edgebreaker with it: `3 * faces`.
    pub max_points: u64,
    /// Sequential mesh only: index coding (0 entropy-compressed, otherwise raw).
    pub index_method: u8,
    /// Edgebreaker only: traversal decoder type (0 standard, 1 predictive,
    /// 2 valence).
    pub traversal: u8,
    /// Edgebreaker, streams older than 2.2 only: `num_new_vertices`. The
    /// decoder reads it but allocates nothing from it.
    pub new_vertices: u64,
    /// Edgebreaker: number of encoded vertices (same as `points`).
    pub encoded_vertices: u64,
    /// Edgebreaker: number of non-position attribute connectivity data sets.
    pub attribute_data: u8,
    /// Edgebreaker: number of encoded traversal symbols.
    pub symbols: u64,
    /// Edgebreaker: number of encoded split symbols.
    pub split_symbols: u64,
    /// Edgebreaker, streams older than 2.2 only: size of the traversal data
    /// that precedes the topology-split events.
    pub connectivity_size: u64,
    /// Edgebreaker: number of topology split events.
    pub topology_splits: u64,
    /// Minimum prefix length of the input that this reader needs (one past the
    /// furthest byte it read).
    pub bytes_read: u64,
}

const fn ver(major: u8, minor: u8) -> u16 {
    ((major as u16) << 8) | (minor as u16)
}

/// Largest face count the decoder accepts
/// (`std::numeric_limits<CornerIndex::ValueType>::max() / 3` with a u32 index).
const MAX_FACES: u64 = 0xffff_ffff / 3;
/// `kMaxSubmetadataLevel` in metadata_decoder.cc.
const MAX_SUBMETADATA_LEVEL: u32 = 1000;

struct Reader<'a> {
    b: &'a [u8],
    pos: usize,
    section: &'static str,
    furthest: usize,
}

impl<'a> Reader<'a> {
    fn new(b: &'a [u8]) -> Self {
        Reader {
            b,
            pos: 0,
            section: "header",
            furthest: 0,
        }
    }

    fn short(&self) -> String {
        format!("the {} is cut short at byte {}", self.section, self.b.len())
    }

    fn remaining(&self) -> u64 {
        self.b.len().saturating_sub(self.pos) as u64
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self.pos.checked_add(n).ok_or_else(|| self.short())?;
        let s = self.b.get(self.pos..end).ok_or_else(|| self.short())?;
        self.pos = end;
        if end > self.furthest {
            self.furthest = end;
        }
        Ok(s)
    }

    fn skip(&mut self, n: u64) -> Result<(), String> {
        let n = usize::try_from(n).map_err(|_| self.short())?;
        self.take(n).map(|_| ())
    }

    fn u8(&mut self) -> Result<u8, String> {
        match self.take(1)? {
            [a] => Ok(*a),
            _ => Err(self.short()),
        }
    }

    fn u16(&mut self) -> Result<u16, String> {
        match self.take(2)? {
            [a, b] => Ok(u16::from_le_bytes([*a, *b])),
            _ => Err(self.short()),
        }
    }

    fn u32(&mut self) -> Result<u32, String> {
        match self.take(4)? {
            [a, b, c, d] => Ok(u32::from_le_bytes([*a, *b, *c, *d])),
            _ => Err(self.short()),
        }
    }

    /// `DecodeVarint<uint32_t>`: at most 5 bytes, value truncated to 32 bits.
    fn varint32(&mut self) -> Result<u32, String> {
        let start = self.pos;
        let mut value: u64 = 0;
        let mut shift: u32 = 0;
        for _ in 0..5 {
            let byte = self.u8()?;
            value |= u64::from(byte & 0x7f) << shift;
            if byte & 0x80 == 0 {
                return Ok(value as u32); // truncation, exactly like the decoder
            }
            shift += 7;
        }
        Err(format!(
            "varint longer than 5 bytes at byte {} in the {}",
            start, self.section
        ))
    }

    /// Fixed u32 before `switch_version`, varint from it on.
    fn count(&mut self, version: u16, switch_version: u16) -> Result<u64, String> {
        if version < switch_version {
            self.u32().map(u64::from)
        } else {
            self.varint32().map(u64::from)
        }
    }
}

/// Reads the Draco header and the connectivity header of `bytes`.
pub fn read(bytes: &[u8]) -> Result<Header, String> {
    let mut r = Reader::new(bytes);
    let mut h = Header::default();

    // The magic comes first, so that non-Draco input gets the clearest message.
    match bytes.get(..5) {
        Some(m) if m == b"DRACO" => {}
        Some(_) => return Err("the buffer is not a Draco stream (no DRACO magic)".into()),
        None => {
            if b"DRACO".starts_with(bytes) {
                return Err(r.short());
            }
            return Err("the buffer is not a Draco stream (no DRACO magic)".into());
        }
    }
    r.take(5)?;
    h.major = r.u8()?;
    h.minor = r.u8()?;
    h.encoder_type = r.u8()?;
    h.method = r.u8()?;
    h.flags = r.u16()?;

    let (max_minor, kind) = match h.encoder_type {
        0 => (3u8, "point cloud"),
        1 => (2u8, "mesh"),
        t => {
            return Err(format!(
                "encoder type {} is neither a point cloud (0) nor a mesh (1)",
                t
            ))
        }
    };
    if h.method > 1 {
        return Err(format!("{} encoding method {} is not supported", kind, h.method));
    }
    if h.major < 1 || h.major > 2 || (h.major == 2 && h.minor > max_minor) {
        return Err(format!(
            "version {}.{} is not supported (libdraco 1.5 reads {} bitstreams 1.x to 2.{})",
            h.major, h.minor, kind, max_minor
        ));
    }
    let v = ver(h.major, h.minor);

    if v >= ver(1, 3) && (h.flags & 0x8000) != 0 {
        r.section = "metadata block";
        let start = r.pos;
        skip_geometry_metadata(&mut r)?;
        h.metadata_len = r.pos.saturating_sub(start) as u64;
    }

    if h.encoder_type == 0 {
        r.section = "point cloud header";
        let n = r.u32()?;
        if h.method == 1 {
            // PointCloudKdTreeDecoder rejects negative counts.
            if n > i32::MAX as u32 {
                return Err(format!("negative point count {}", n as i32));
            }
        }
        // PointCloudSequentialDecoder passes the i32 on unchecked; it becomes
        // a u32 point count, which is what is reported here.
        h.points = u64::from(n);
        h.max_points = h.points;
    } else if h.method == 0 {
        read_sequential(&mut r, v, &mut h)?;
    } else {
        read_edgebreaker(&mut r, v, &mut h)?;
    }
    h.bytes_read = r.furthest as u64;
    Ok(h)
}

fn read_sequential(r: &mut Reader, v: u16, h: &mut Header) -> Result<(), String> {
    r.section = "sequential connectivity header";
    let faces = r.count(v, ver(2, 2))?;
    let points = r.count(v, ver(2, 2))?;
    if faces > MAX_FACES {
        return Err(format!("{} faces exceed the decoder limit of {}", faces, MAX_FACES));
    }
    if faces > r.remaining() / 3 {
        return Err(format!(
            "{} faces cannot fit in the {} bytes left in the stream",
            faces,
            r.remaining()
        ));
    }
    // libdraco 1.5.5 check (dropped in later releases).
    if points > faces * 3 {
        return Err(format!("{} points exceed 3 x {} faces", points, faces));
    }
    h.index_method = r.u8()?;
    h.faces = faces;
    h.points = points;
    h.max_points = points;
    Ok(())
}

fn read_edgebreaker(r: &mut Reader, v: u16, h: &mut Header) -> Result<(), String> {
    r.section = "edgebreaker connectivity header";
    h.traversal = r.u8()?;
    if h.traversal > 2 {
        return Err(format!("edgebreaker traversal type {} is not supported", h.traversal));
    }
    if v < ver(2, 2) {
        h.new_vertices = r.count(v, ver(2, 0))?;
    }
    let enc_verts = r.count(v, ver(2, 0))?;
    let faces = r.count(v, ver(2, 0))?;
    if faces > MAX_FACES {
        return Err(format!("{} faces exceed the decoder limit of {}", faces, MAX_FACES));
    }
    if enc_verts > faces * 3 {
        return Err(format!("{} vertices exceed 3 x {} faces", enc_verts, faces));
    }
    h.attribute_data = r.u8()?;
    let symbols = r.count(v, ver(2, 0))?;
    if faces < symbols {
        return Err(format!("{} symbols exceed {} faces", symbols, faces));
    }
    if faces > symbols + symbols / 3 {
        return Err(format!("{} faces exceed 4/3 x {} symbols", faces, symbols));
    }
    let splits = r.count(v, ver(2, 0))?;
    if splits > symbols {
        return Err(format!("{} split symbols exceed {} symbols", splits, symbols));
    }
    // CornerTable::Reset takes the vertex count as an int.
    let vertex_slots = enc_verts + splits;
    if vertex_slots > i32::MAX as u64 {
        return Err(format!("{} vertex slots exceed the decoder limit", vertex_slots));
    }

    let topology_splits = if v < ver(2, 2) {
        let size = r.count(v, ver(2, 0))?;
        if size == 0 || size > r.remaining() {
            return Err(format!(
                "edgebreaker connectivity size {} does not fit in the {} bytes left",
                size,
                r.remaining()
            ));
        }
        h.connectivity_size = size;
        // The topology-split events sit after the traversal data.
        let mut ev = Reader {
            b: r.b,
            pos: r.pos,
            section: "edgebreaker topology split data",
            furthest: r.furthest,
        };
        ev.skip(size)?;
        let n = ev.count(v, ver(2, 0))?;
        r.furthest = r.furthest.max(ev.furthest);
        n
    } else {
        r.section = "edgebreaker topology split data";
        r.varint32().map(u64::from)?
    };
    if topology_splits > faces {
        return Err(format!("{} topology splits exceed {} faces", topology_splits, faces));
    }

    h.faces = faces;
    h.encoded_vertices = enc_verts;
    h.points = enc_verts;
    h.symbols = symbols;
    h.split_symbols = splits;
    h.topology_splits = topology_splits;
    h.max_points = if h.attribute_data == 0 { vertex_slots } else { faces * 3 };
    Ok(())
}

/// Walks `MetadataDecoder::DecodeGeometryMetadata` without storing anything:
/// varint num_att_metadata, then for each one varint att_unique_id and one
/// metadata tree, then the geometry's own metadata tree.
fn skip_geometry_metadata(r: &mut Reader) -> Result<(), String> {
    let num_att = r.varint32()?;
    for _ in 0..num_att {
        // Each iteration consumes at least 3 bytes or fails, so this loop is
        // bounded by the input length.
        r.varint32()?; // att_unique_id
        skip_metadata_tree(r)?;
    }
    skip_metadata_tree(r)
}

/// Walks `MetadataDecoder::DecodeMetadata`. A node is:
/// [name: u8 len + bytes, not on the root] varint num_entries,
/// entries (name, varint size > 0, size bytes), varint num_sub_metadata,
/// followed by the sub-metadata nodes. The decoder keeps an explicit LIFO
/// stack of pending nodes. This code keeps the same order, but stores
/// (level, count) runs, so memory stays bounded by the nesting depth
/// (<= 1002 runs) however many children are declared.
fn skip_metadata_tree(r: &mut Reader) -> Result<(), String> {
    let mut stack: Vec<(u32, u64)> = Vec::new();
    let n = skip_metadata_body(r)?;
    if n > 0 {
        // Children of the root get level 0 (`mp.level` when no parent).
        stack.push((0, n));
    }
    loop {
        let level = match stack.last_mut() {
            None => break,
            Some(top) => {
                if top.1 == 0 {
                    stack.pop();
                    continue;
                }
                top.1 -= 1;
                top.0
            }
        };
        if level > MAX_SUBMETADATA_LEVEL {
            return Err(format!(
                "metadata is nested deeper than {} levels",
                MAX_SUBMETADATA_LEVEL
            ));
        }
        skip_name(r)?;
        let n = skip_metadata_body(r)?;
        if n > 0 {
            stack.push((level + 1, n));
        }
    }
    Ok(())
}

/// Entries plus the sub-metadata count. Returns the number of sub-metadata.
fn skip_metadata_body(r: &mut Reader) -> Result<u64, String> {
    let num_entries = r.varint32()?;
    for _ in 0..num_entries {
        // At least 3 bytes per entry, so this is bounded by the input length.
        skip_name(r)?;
        let size = u64::from(r.varint32()?);
        if size == 0 {
            return Err("a metadata entry has zero size".into());
        }
        if size > r.remaining() {
            return Err(format!(
                "a metadata entry of {} bytes does not fit in the {} bytes left",
                size,
                r.remaining()
            ));
        }
        r.skip(size)?;
    }
    let num_sub = u64::from(r.varint32()?);
    if num_sub > r.remaining() {
        return Err(format!(
            "{} sub-metadata blocks cannot fit in the {} bytes left",
            num_sub,
            r.remaining()
        ));
    }
    Ok(num_sub)
}

fn skip_name(r: &mut Reader) -> Result<(), String> {
    let len = r.u8()?;
    r.skip(u64::from(len))
}

#[cfg(test)]
mod tests;
