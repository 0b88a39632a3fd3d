//! Tables handed to pyarrow through the Arrow PyCapsule interface (`__arrow_c_stream__`): pyarrow
//! imports the batches' buffers as they are, without a copy or a row-by-row conversion.

use std::sync::Mutex;

use arrow_array::ffi_stream::FFI_ArrowArrayStream;
use arrow_array::{RecordBatch, RecordBatchIterator};
use arrow_schema::SchemaRef;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyCapsule;

/// Batches of one schema, exported once as an Arrow C stream.
#[pyclass(frozen, name = "ArrowStream", module = "quadviz")]
pub struct ArrowStream {
    batches: Mutex<Option<(SchemaRef, Vec<RecordBatch>)>>,
}

impl ArrowStream {
    pub fn new(schema: SchemaRef, batches: Vec<RecordBatch>) -> Self {
        Self {
            batches: Mutex::new(Some((schema, batches))),
        }
    }

    /// The batches as a `pyarrow.Table`.
    pub fn table<'py>(py: Python<'py>, schema: SchemaRef, batches: Vec<RecordBatch>) -> PyResult<Bound<'py, PyAny>> {
        let stream = Bound::new(py, Self::new(schema, batches))?;
        py.import("pyarrow")?.call_method1("table", (stream,))
    }
}

#[pymethods]
impl ArrowStream {
    /// The Arrow PyCapsule interface: the stream, handed over once. `requested_schema` is not
    /// honoured (the batches are what they are; pyarrow casts if it must).
    #[pyo3(signature = (requested_schema = None))]
    fn __arrow_c_stream__<'py>(
        &self,
        py: Python<'py>,
        requested_schema: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyCapsule>> {
        let _ = requested_schema;
        let taken = self.batches.lock().ok().and_then(|mut slot| slot.take());
        let Some((schema, batches)) = taken else {
            return Err(PyRuntimeError::new_err("this Arrow stream was already read"));
        };
        let reader = RecordBatchIterator::new(batches.into_iter().map(Ok), schema);
        let stream = FFI_ArrowArrayStream::new(Box::new(reader));
        // The capsule's pointer is the stream itself; a consumer moves it out, and a stream left
        // unread is released when the capsule is dropped.
        PyCapsule::new_with_value(py, stream, c"arrow_array_stream")
    }
}
