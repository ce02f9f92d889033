//! `#[derive(Numbers)]` for the messages of railvti-log: visits every field
//! in the order it is declared, so a message's numbers follow its type (and
//! its schema, which schemars derives from the same fields). Field attributes:
//!
//! - `#[numbers(skip)]`: not visited (a value fixed for the run that is not
//!   a number, such as an enum);
//! - `#[numbers(len)]`: an array whose length changes from message to
//!   message (end-of-run channels): its length is visited before its
//!   elements (`railvti_log`'s `numbers::len`);
//! - `#[numbers(nullable)]`: an `Option<f64>` that may be missing in one
//!   message and present in the next, visited as NaN when missing.
//!
//! Every other field is visited by its own `Numbers` (numbers as they are,
//! integers and flags as `f64`, strings not at all, options when present,
//! arrays element by element).
//!
//! ```ignore
//! #[derive(Numbers)]
//! struct Probe { name: String, x_m: f64, #[numbers(nullable)] peak_n: Option<f64> }
//! ```

use proc_macro::TokenStream;
use quote::quote;
use syn::{Data, DeriveInput, Fields, parse_macro_input};

/// Implements `crate::numbers::Numbers` over the fields in declaration order.
#[proc_macro_derive(Numbers, attributes(numbers))]
pub fn derive_numbers(input: TokenStream) -> TokenStream {
    let input = parse_macro_input!(input as DeriveInput);
    match expand(&input) {
        Ok(ts) => ts.into(),
        Err(e) => e.to_compile_error().into(),
    }
}

/// How a field is visited.
enum Visit {
    Skip,
    Own,
    Len,
    Nullable,
}

fn expand(input: &DeriveInput) -> syn::Result<proc_macro2::TokenStream> {
    let Data::Struct(data) = &input.data else {
        return Err(syn::Error::new_spanned(
            input,
            "derive(Numbers) takes a struct",
        ));
    };
    let Fields::Named(fields) = &data.fields else {
        return Err(syn::Error::new_spanned(
            input,
            "derive(Numbers) takes named fields",
        ));
    };
    let mut visits = Vec::new();
    for field in &fields.named {
        let mut visit = Visit::Own;
        for attr in field.attrs.iter().filter(|a| a.path().is_ident("numbers")) {
            attr.parse_nested_meta(|meta| {
                visit = if meta.path.is_ident("skip") {
                    Visit::Skip
                } else if meta.path.is_ident("len") {
                    Visit::Len
                } else if meta.path.is_ident("nullable") {
                    Visit::Nullable
                } else {
                    return Err(meta.error("expected `skip`, `len` or `nullable`"));
                };
                Ok(())
            })?;
        }
        let name = field.ident.as_ref().expect("named field");
        visits.push(match visit {
            Visit::Skip => quote! {},
            Visit::Own => quote! { crate::numbers::Numbers::numbers(&mut self.#name, f); },
            Visit::Len => quote! {
                crate::numbers::len(&mut self.#name, f);
                crate::numbers::Numbers::numbers(&mut self.#name, f);
            },
            Visit::Nullable => quote! { crate::numbers::nullable(&mut self.#name, f); },
        });
    }
    let ty = &input.ident;
    let (impl_generics, ty_generics, where_clause) = input.generics.split_for_impl();
    Ok(quote! {
        impl #impl_generics crate::numbers::Numbers for #ty #ty_generics #where_clause {
            fn numbers(&mut self, f: &mut dyn FnMut(&mut f64)) {
                #(#visits)*
            }
        }
    })
}
