//! The few HDF5 calls a snapshot needs (files, groups, attributes, contiguous
//! datasets), safe over the C library's API (hdf5-metno-sys). The C library,
//! not a higher binding, keeps the `hdf5` feature from changing the features of
//! the crates the solver is built with, so enabling it does not rebuild the solver.

use hdf5_metno_sys::h5::{herr_t, H5open};
use hdf5_metno_sys::h5a::{H5Aclose, H5Acreate2, H5Awrite};
use hdf5_metno_sys::h5d::{H5Dclose, H5Dcreate2, H5Dwrite};
use hdf5_metno_sys::h5e::{H5Eset_auto2, H5E_DEFAULT};
use hdf5_metno_sys::h5f::{H5Fclose, H5Fcreate, H5F_ACC_TRUNC};
use hdf5_metno_sys::h5g::{H5Gclose, H5Gcreate2};
use hdf5_metno_sys::h5i::hid_t;
use hdf5_metno_sys::h5p::H5P_DEFAULT;
use hdf5_metno_sys::h5s::{H5S_class_t, H5Sclose, H5Screate, H5Screate_simple, H5S_ALL};
use hdf5_metno_sys::h5t::{
    H5Tclose, H5Tcopy, H5Tset_size, H5T_C_S1, H5T_NATIVE_DOUBLE, H5T_NATIVE_FLOAT, H5T_NATIVE_INT32, H5T_NATIVE_INT64,
    H5T_NATIVE_UINT32, H5T_NATIVE_UINT64,
};
use std::ffi::{c_void, CString};
use std::path::Path;

/// A number type HDF5 stores natively.
pub trait Native: Copy {
    /// The library's id of the type (valid once the library is open).
    fn type_id() -> hid_t;
}

macro_rules! native {
    ($rust:ty, $hdf5:ident) => {
        impl Native for $rust {
            fn type_id() -> hid_t {
                *$hdf5
            }
        }
    };
}
native!(f64, H5T_NATIVE_DOUBLE);
native!(f32, H5T_NATIVE_FLOAT);
native!(i32, H5T_NATIVE_INT32);
native!(i64, H5T_NATIVE_INT64);
native!(u32, H5T_NATIVE_UINT32);
native!(u64, H5T_NATIVE_UINT64);

/// An open object of the library, closed when dropped.
struct Handle {
    id: hid_t,
    close: unsafe extern "C" fn(hid_t) -> herr_t,
}

impl Drop for Handle {
    fn drop(&mut self) {
        // SAFETY: `id` is an object this handle opened and has not closed.
        unsafe { (self.close)(self.id) };
    }
}

/// `id` as a handle, or the error of the call that failed to make it.
fn opened(id: hid_t, close: unsafe extern "C" fn(hid_t) -> herr_t, what: &str) -> Result<Handle, String> {
    if id < 0 {
        Err(format!("HDF5 could not {what}"))
    } else {
        Ok(Handle { id, close })
    }
}

fn done(status: herr_t, what: &str) -> Result<(), String> {
    if status < 0 {
        Err(format!("HDF5 could not {what}"))
    } else {
        Ok(())
    }
}

fn c_name(name: &str) -> Result<CString, String> {
    CString::new(name).map_err(|_| format!("the name `{name}` holds a NUL byte"))
}

/// A dataspace of the given dimensions.
fn space(dims: &[u64]) -> Result<Handle, String> {
    // SAFETY: `dims` outlives the call, which copies it; a null maximum means "as dims".
    let id = unsafe { H5Screate_simple(dims.len() as i32, dims.as_ptr(), std::ptr::null()) };
    opened(id, H5Sclose, "create a dataspace")
}

/// A group or the file itself: where groups, datasets and attributes go.
pub struct Location(Handle);

/// A dataset, which takes attributes like a group.
pub struct Dataset(Location);

impl Dataset {
    pub fn location(&self) -> &Location {
        &self.0
    }
}

/// A new HDF5 file (truncating one of the same name).
pub fn create_file(path: &Path) -> Result<Location, String> {
    // SAFETY: H5open may be called any number of times; turning the automatic
    // error printing off leaves errors to the return values checked here.
    unsafe {
        done(H5open(), "start")?;
        H5Eset_auto2(H5E_DEFAULT, None, std::ptr::null_mut());
    }
    let name = c_name(&path.to_string_lossy())?;
    // SAFETY: `name` is a valid C string for the duration of the call.
    let id = unsafe { H5Fcreate(name.as_ptr(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT) };
    Ok(Location(opened(id, H5Fclose, "create the file")?))
}

impl Location {
    /// Closes the file, reporting a failure to write it out; every group and
    /// dataset of it must be closed (dropped) before.
    pub fn close(self) -> Result<(), String> {
        let handle = std::mem::ManuallyDrop::new(self.0);
        // SAFETY: the handle's object is open, and is closed once, here.
        done(unsafe { (handle.close)(handle.id) }, "close the file")
    }

    pub fn group(&self, name: &str) -> Result<Location, String> {
        let c = c_name(name)?;
        // SAFETY: a valid location id and C string; default property lists.
        let id = unsafe { H5Gcreate2(self.0.id, c.as_ptr(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT) };
        Ok(Location(opened(id, H5Gclose, &format!("create group {name}"))?))
    }

    /// A one-dimensional numeric attribute (length 1 for a scalar, as SWIFT writes them).
    pub fn attribute<T: Native>(&self, name: &str, values: &[T]) -> Result<(), String> {
        let c = c_name(name)?;
        let space = space(&[values.len() as u64])?;
        // SAFETY: valid ids; `values` holds as many elements of the native type as the space.
        unsafe {
            let id = H5Acreate2(self.0.id, c.as_ptr(), T::type_id(), space.id, H5P_DEFAULT, H5P_DEFAULT);
            let attribute = opened(id, H5Aclose, &format!("create attribute {name}"))?;
            done(H5Awrite(attribute.id, T::type_id(), values.as_ptr() as *const c_void), &format!("write {name}"))
        }
    }

    /// A scalar fixed-length ASCII string attribute, NUL-terminated.
    pub fn text(&self, name: &str, text: &str) -> Result<(), String> {
        let c = c_name(name)?;
        let value = c_name(text)?;
        let bytes = value.as_bytes_with_nul();
        // SAFETY: valid ids; the string type is `bytes.len()` long, as is the buffer.
        unsafe {
            let kind = opened(H5Tcopy(*H5T_C_S1), H5Tclose, "copy the string type")?;
            done(H5Tset_size(kind.id, bytes.len()), "size a string type")?;
            let scalar = opened(H5Screate(H5S_class_t::H5S_SCALAR), H5Sclose, "create a scalar dataspace")?;
            let id = H5Acreate2(self.0.id, c.as_ptr(), kind.id, scalar.id, H5P_DEFAULT, H5P_DEFAULT);
            let attribute = opened(id, H5Aclose, &format!("create attribute {name}"))?;
            done(H5Awrite(attribute.id, kind.id, bytes.as_ptr() as *const c_void), &format!("write {name}"))
        }
    }

    /// A dataset of `rows` x `columns` (one dimension when `columns` is 1), row-major.
    pub fn dataset<T: Native>(&self, name: &str, values: &[T], columns: usize) -> Result<Dataset, String> {
        let c = c_name(name)?;
        let rows = (values.len() / columns) as u64;
        let space = if columns == 1 { space(&[rows])? } else { space(&[rows, columns as u64])? };
        // SAFETY: valid ids; `values` holds rows x columns elements of the native type.
        unsafe {
            let id = H5Dcreate2(self.0.id, c.as_ptr(), T::type_id(), space.id, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
            let data = opened(id, H5Dclose, &format!("create dataset {name}"))?;
            let status =
                H5Dwrite(data.id, T::type_id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.as_ptr() as *const c_void);
            done(status, &format!("write dataset {name}"))?;
            Ok(Dataset(Location(data)))
        }
    }
}
