//! `modelDescription.xml` generation (FMI 2.0, Co-Simulation only).

use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, BytesText, Event};

use crate::description::{Causality, ModelDescription, VarType};

/// Formats a float so that it parses back as the same `xs:double` (shortest round-trip form;
/// integer values keep a `.0`, infinities are `INF`/`-INF`).
pub fn xml_double(x: f64) -> String {
    if x.is_nan() {
        "NaN".into()
    } else if x == f64::INFINITY {
        "INF".into()
    } else if x == f64::NEG_INFINITY {
        "-INF".into()
    } else {
        format!("{x:?}")
    }
}

fn b(x: bool) -> &'static str {
    if x { "true" } else { "false" }
}

type Attrs<'a> = Vec<(&'a str, String)>;

struct Xml {
    w: Writer<Vec<u8>>,
}

impl Xml {
    fn event(&mut self, e: Event<'_>) {
        // Writing into a Vec<u8> cannot fail.
        self.w.write_event(e).expect("writing XML into memory cannot fail");
    }

    fn start(name: &str, attrs: &Attrs<'_>) -> BytesStart<'static> {
        let mut s = BytesStart::new(name.to_owned());
        for (k, v) in attrs {
            s.push_attribute((*k, v.as_str()));
        }
        s
    }

    fn open(&mut self, name: &str, attrs: Attrs<'_>) {
        let s = Self::start(name, &attrs);
        self.event(Event::Start(s));
    }

    fn empty(&mut self, name: &str, attrs: Attrs<'_>) {
        let s = Self::start(name, &attrs);
        self.event(Event::Empty(s));
    }

    fn close(&mut self, name: &str) {
        self.event(Event::End(BytesEnd::new(name.to_owned())));
    }

    fn comment(&mut self, text: &str) {
        self.event(Event::Comment(BytesText::from_escaped(text.to_owned())));
    }
}

fn push_opt<'a>(attrs: &mut Attrs<'a>, key: &'a str, v: Option<&str>) {
    if let Some(v) = v {
        attrs.push((key, v.to_owned()));
    }
}

fn push_f64<'a>(attrs: &mut Attrs<'a>, key: &'a str, v: Option<f64>) {
    if let Some(v) = v {
        attrs.push((key, xml_double(v)));
    }
}

/// The complete `modelDescription.xml` of a description (which should have passed
/// [`ModelDescription::validate`]). Deterministic: no date, no randomness.
pub fn model_description_xml(desc: &ModelDescription) -> String {
    let mut x = Xml { w: Writer::new_with_indent(Vec::new(), b' ', 2) };
    x.event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)));

    let mut root: Attrs<'_> =
        vec![("fmiVersion", "2.0".into()), ("modelName", desc.model_name.into()), ("guid", desc.guid())];
    push_opt(&mut root, "description", desc.description);
    push_opt(&mut root, "author", desc.author);
    push_opt(&mut root, "version", desc.version);
    push_opt(&mut root, "copyright", desc.copyright);
    push_opt(&mut root, "license", desc.license);
    push_opt(&mut root, "generationTool", desc.generation_tool);
    root.push(("variableNamingConvention", desc.naming_convention.as_str().into()));
    root.push(("numberOfEventIndicators", "0".into()));
    x.open("fmiModelDescription", root);

    let c = &desc.capabilities;
    x.empty(
        "CoSimulation",
        vec![
            ("modelIdentifier", desc.model_identifier.into()),
            ("needsExecutionTool", b(c.needs_execution_tool).into()),
            ("canHandleVariableCommunicationStepSize", b(c.can_handle_variable_communication_step_size).into()),
            ("canInterpolateInputs", b(c.can_interpolate_inputs).into()),
            ("maxOutputDerivativeOrder", c.max_output_derivative_order.to_string()),
            ("canRunAsynchronuously", b(c.can_run_asynchronuously).into()),
            ("canBeInstantiatedOnlyOncePerProcess", b(c.can_be_instantiated_only_once_per_process).into()),
            ("canNotUseMemoryManagementFunctions", b(c.can_not_use_memory_management_functions).into()),
            ("canGetAndSetFMUstate", b(c.can_get_and_set_fmu_state).into()),
            ("canSerializeFMUstate", b(c.can_serialize_fmu_state).into()),
            ("providesDirectionalDerivative", b(c.provides_directional_derivative).into()),
        ],
    );

    if !desc.units.is_empty() {
        x.open("UnitDefinitions", vec![]);
        for u in desc.units {
            match u.base {
                None => x.empty("Unit", vec![("name", u.name.into())]),
                Some(base) => {
                    x.open("Unit", vec![("name", u.name.into())]);
                    let mut a: Attrs<'_> = base
                        .exponents()
                        .into_iter()
                        .filter(|(_, e)| *e != 0)
                        .map(|(n, e)| (n, e.to_string()))
                        .collect();
                    if base.factor != 1.0 {
                        a.push(("factor", xml_double(base.factor)));
                    }
                    if base.offset != 0.0 {
                        a.push(("offset", xml_double(base.offset)));
                    }
                    x.empty("BaseUnit", a);
                    x.close("Unit");
                }
            }
        }
        x.close("UnitDefinitions");
    }

    if !desc.types.is_empty() {
        x.open("TypeDefinitions", vec![]);
        for t in desc.types {
            let mut a: Attrs<'_> = vec![("name", t.name.into())];
            push_opt(&mut a, "description", t.description);
            x.open("SimpleType", a);
            let mut r: Attrs<'_> = vec![];
            push_opt(&mut r, "quantity", t.quantity);
            push_opt(&mut r, "unit", t.unit);
            push_f64(&mut r, "min", t.min);
            push_f64(&mut r, "max", t.max);
            push_f64(&mut r, "nominal", t.nominal);
            x.empty("Real", r);
            x.close("SimpleType");
        }
        x.close("TypeDefinitions");
    }

    x.open("LogCategories", vec![]);
    for cat in desc.all_log_categories() {
        let mut a: Attrs<'_> = vec![("name", cat.name.into())];
        push_opt(&mut a, "description", cat.description);
        x.empty("Category", a);
    }
    x.close("LogCategories");

    let de = &desc.default_experiment;
    if de.start_time.is_some() || de.stop_time.is_some() || de.tolerance.is_some() || de.step_size.is_some() {
        let mut a: Attrs<'_> = vec![];
        push_f64(&mut a, "startTime", de.start_time);
        push_f64(&mut a, "stopTime", de.stop_time);
        push_f64(&mut a, "tolerance", de.tolerance);
        push_f64(&mut a, "stepSize", de.step_size);
        x.empty("DefaultExperiment", a);
    }

    if desc.variables.is_empty() {
        x.empty("ModelVariables", vec![]);
    } else {
        x.open("ModelVariables", vec![]);
        for (i, v) in desc.variables.iter().enumerate() {
            x.comment(&format!(" index=\"{}\" ", i + 1));
            let mut a: Attrs<'_> = vec![("name", v.name.into()), ("valueReference", v.value_reference.to_string())];
            push_opt(&mut a, "description", v.description);
            a.push(("causality", v.causality.as_str().into()));
            a.push(("variability", v.variability.as_str().into()));
            // The effective initial is written explicitly (never for inputs and the independent
            // variable, which must not have one) so that every importer agrees on it.
            if let Some(init) = v.effective_initial() {
                a.push(("initial", init.as_str().into()));
            }
            x.open("ScalarVariable", a);
            match v.kind {
                VarType::Real { start, unit, declared_type, min, max, nominal } => {
                    let mut r: Attrs<'_> = vec![];
                    push_opt(&mut r, "declaredType", declared_type);
                    push_opt(&mut r, "unit", unit);
                    push_f64(&mut r, "min", min);
                    push_f64(&mut r, "max", max);
                    push_f64(&mut r, "nominal", nominal);
                    push_f64(&mut r, "start", start);
                    x.empty("Real", r);
                }
                VarType::Integer { start, min, max } => {
                    let mut r: Attrs<'_> = vec![];
                    if let Some(m) = min {
                        r.push(("min", m.to_string()));
                    }
                    if let Some(m) = max {
                        r.push(("max", m.to_string()));
                    }
                    if let Some(s) = start {
                        r.push(("start", s.to_string()));
                    }
                    x.empty("Integer", r);
                }
                VarType::Boolean { start } => {
                    let mut r: Attrs<'_> = vec![];
                    if let Some(s) = start {
                        r.push(("start", b(s).into()));
                    }
                    x.empty("Boolean", r);
                }
                VarType::String { start } => {
                    let mut r: Attrs<'_> = vec![];
                    push_opt(&mut r, "start", start);
                    x.empty("String", r);
                }
            }
            x.close("ScalarVariable");
        }
        x.close("ModelVariables");
    }

    let unknown = |x: &mut Xml, index: usize, deps: Option<Vec<usize>>| {
        let mut a: Attrs<'_> = vec![("index", index.to_string())];
        if let Some(d) = deps {
            let list: Vec<String> = d.iter().map(usize::to_string).collect();
            a.push(("dependencies", list.join(" ")));
        }
        x.empty("Unknown", a);
    };
    let outputs: Vec<usize> =
        (0..desc.variables.len()).filter(|i| desc.variables[*i].causality == Causality::Output).collect();
    let initial_unknowns: Vec<usize> =
        (0..desc.variables.len()).filter(|i| desc.variables[*i].is_initial_unknown()).collect();
    if outputs.is_empty() && initial_unknowns.is_empty() {
        x.empty("ModelStructure", vec![]);
    } else {
        x.open("ModelStructure", vec![]);
        for (tag, list, initial) in [("Outputs", &outputs, false), ("InitialUnknowns", &initial_unknowns, true)] {
            if !list.is_empty() {
                x.open(tag, vec![]);
                for i in list {
                    unknown(&mut x, i + 1, desc.dependency_indices(&desc.variables[*i], initial));
                }
                x.close(tag);
            }
        }
        x.close("ModelStructure");
    }

    x.close("fmiModelDescription");
    let mut s = String::from_utf8(x.w.into_inner()).expect("quick-xml writes UTF-8");
    s.push('\n');
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::description::*;
    use Causality as C;
    use Variability as V;
    use fmi_schema::fmi2::{
        Causality as XC, Fmi2ModelDescription, Initial as XI, ScalarVariableElement, Variability as XV,
    };
    use std::str::FromStr;

    static UNITS: &[UnitDefinition] = &[
        UnitDefinition::new("s", BaseUnit::ONE.s(1)),
        UnitDefinition::new("m", BaseUnit::ONE.m(1)),
        UnitDefinition::new("N/m", BaseUnit::ONE.kg(1).s(-2)),
        UnitDefinition::new("degC", BaseUnit::ONE.k(1).offset(273.15)),
        UnitDefinition::new("1", BaseUnit::ONE),
    ];
    static TYPES: &[TypeDefinition] = &[TypeDefinition::real("Stiffness").quantity("Stiffness").unit("N/m").min(0.0)];
    static VARS: &[ScalarVariable] = &[
        ScalarVariable::real("time", 0, C::Independent, V::Continuous).unit("s"),
        ScalarVariable::real("k", 1, C::Parameter, V::Tunable)
            .declared_type("Stiffness")
            .start(1000.0)
            .description("spring <stiffness> & \"rate\""),
        ScalarVariable::real("u", 2, C::Input, V::Continuous).unit("m").start(0.0).min(-1.0).max(f64::INFINITY),
        ScalarVariable::real("y", 3, C::Output, V::Continuous).unit("m").depends_on(&[2]).initially_depends_on(&[1, 2]),
        ScalarVariable::real("y0", 4, C::Output, V::Continuous).initial(Initial::Exact).start(1e-7),
        ScalarVariable::real("kc", 5, C::CalculatedParameter, V::Fixed).initially_depends_on(&[]),
        ScalarVariable::integer("n", 0, C::Parameter, V::Fixed).start_integer(3).min_integer(1),
        ScalarVariable::boolean("flag", 0, C::Output, V::Discrete).depends_on(&[]),
        ScalarVariable::string("label", 0, C::Parameter, V::Fixed).start_string("a&b"),
        ScalarVariable::real("T", 6, C::Local, V::Continuous).unit("degC"),
    ];

    static DESC: ModelDescription = ModelDescription::new("Test model", "TestModel", VARS)
        .description("A test")
        .author("me")
        .version("1.2")
        .units(UNITS)
        .types(TYPES)
        .log_categories(&[LogCategory::new("logModel", "Model messages")])
        .default_experiment(DefaultExperiment {
            start_time: Some(0.0),
            stop_time: Some(2.0),
            tolerance: None,
            step_size: Some(1e-3),
        });

    #[test]
    fn doubles_round_trip() {
        for x in [0.0, 1.0, -2.5, 0.1, 1e-7, 1e300, 123456789.0, f64::MIN_POSITIVE] {
            let s = xml_double(x);
            assert_eq!(s.parse::<f64>().unwrap(), x, "{s}");
        }
        assert_eq!(xml_double(1.0), "1.0");
        assert_eq!(xml_double(f64::INFINITY), "INF");
        assert_eq!(xml_double(f64::NEG_INFINITY), "-INF");
    }

    #[test]
    fn xml_is_deterministic() {
        DESC.validate().unwrap();
        if std::env::var_os("FMI2CS_PRINT_XML").is_some() {
            println!("{}", model_description_xml(&DESC));
        }
        assert_eq!(model_description_xml(&DESC), model_description_xml(&DESC));
    }

    #[test]
    fn xml_parses_back_with_fmi_schema() {
        let xml = model_description_xml(&DESC);
        let md = Fmi2ModelDescription::from_str(&xml).unwrap_or_else(|e| panic!("{e}\n{xml}"));
        assert_eq!(md.fmi_version, "2.0");
        assert_eq!(md.model_name, "Test model");
        assert_eq!(md.guid, DESC.guid());
        assert_eq!(md.description.as_deref(), Some("A test"));
        assert_eq!(md.variable_naming_convention.as_deref(), Some("structured"));
        assert_eq!(md.number_of_event_indicators, Some(0));
        assert!(md.model_exchange.is_none());
        let cs = md.co_simulation.as_ref().unwrap();
        assert_eq!(cs.model_identifier, "TestModel");
        assert_eq!(cs.can_get_and_set_fmu_state, Some(true));
        assert_eq!(cs.can_serialize_fmu_state, Some(true));
        assert_eq!(cs.can_handle_variable_communication_step_size, Some(true));
        assert_eq!(cs.provides_directional_derivative, Some(false));
        assert_eq!(cs.max_output_derivative_order, Some(0));

        let units = md.unit_definitions.as_ref().unwrap();
        let names: Vec<&str> = units.units.iter().map(|u| u.name.as_str()).collect();
        assert_eq!(names, ["s", "m", "N/m", "degC", "1"]);
        let nm = units.units[2].base_unit.as_ref().unwrap();
        assert_eq!((nm.kg, nm.s, nm.m), (Some(1), Some(-2), None));
        let degc = units.units[3].base_unit.as_ref().unwrap();
        assert_eq!((degc.k, degc.offset, degc.factor), (Some(1), Some(273.15), None));
        let types = md.type_definitions.as_ref().unwrap();
        assert_eq!(types.types[0].name, "Stiffness");

        let cats: Vec<&str> = md.log_categories.as_ref().unwrap().categories.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(
            cats,
            ["logModel", "logStatusWarning", "logStatusDiscard", "logStatusError", "logStatusFatal", "logAll"]
        );
        let de = md.default_experiment.as_ref().unwrap();
        assert_eq!((de.start_time, de.stop_time, de.tolerance, de.step_size), (Some(0.0), Some(2.0), None, Some(1e-3)));

        let vars = &md.model_variables.variables;
        assert_eq!(vars.len(), VARS.len());
        for (x, v) in vars.iter().zip(VARS) {
            assert_eq!(x.name, v.name);
            assert_eq!(x.value_reference, v.value_reference);
            assert_eq!(x.causality.to_string(), v.causality.as_str());
            assert_eq!(x.variability.as_ref().map(|v| v.to_string()).as_deref(), Some(v.variability.as_str()));
            assert_eq!(
                x.initial.as_ref().map(|i| i.to_string()),
                v.effective_initial().map(|i| i.as_str().to_string()),
                "{}",
                v.name
            );
        }
        assert_eq!(vars[0].causality, XC::Independent);
        assert_eq!(vars[1].variability, Some(XV::Tunable));
        assert_eq!(vars[1].description.as_deref(), Some("spring <stiffness> & \"rate\""));
        assert_eq!(vars[3].initial, Some(XI::Calculated));
        assert_eq!(vars[2].initial, None, "inputs must not have initial");
        match &vars[1].elem {
            ScalarVariableElement::Real(r) => {
                assert_eq!(r.start, Some(1000.0));
                assert_eq!(r.declared_type.as_deref(), Some("Stiffness"));
            }
            e => panic!("{e:?}"),
        }
        match &vars[4].elem {
            ScalarVariableElement::Real(r) => assert_eq!(r.start, Some(1e-7)),
            e => panic!("{e:?}"),
        }
        match &vars[6].elem {
            ScalarVariableElement::Integer(i) => assert_eq!(i.start, Some(3)),
            e => panic!("{e:?}"),
        }
        assert!(matches!(vars[7].elem, ScalarVariableElement::Boolean(_)));
        assert!(matches!(vars[8].elem, ScalarVariableElement::String));

        // ModelStructure: outputs y (4), y0 (5), flag (8); initial unknowns are the outputs with
        // initial approx/calculated (y, flag) and the calculated parameter kc (6).
        let ms = &md.model_structure;
        let out: Vec<(u32, Vec<u32>)> = ms.outputs.unknowns.iter().map(|u| (u.index, u.dependencies.clone())).collect();
        assert_eq!(out, [(4, vec![3]), (5, vec![]), (8, vec![])]);
        let init: Vec<(u32, Vec<u32>)> =
            ms.initial_unknowns.unknowns.iter().map(|u| (u.index, u.dependencies.clone())).collect();
        assert_eq!(init, [(4, vec![2, 3]), (6, vec![]), (8, vec![])]);
        assert!(ms.derivatives.unknowns.is_empty());
    }

    /// Attributes fmi-schema does not read (units, bounds, and the difference between an omitted
    /// and an empty dependency list) are checked on the raw XML.
    #[test]
    fn raw_attributes_are_written() {
        use quick_xml::Reader;
        let xml = model_description_xml(&DESC);
        let mut reader = Reader::from_str(&xml);
        let mut current = String::new();
        let mut real_attrs: Vec<(String, Vec<(String, String)>)> = vec![];
        let mut unknowns: Vec<Vec<(String, String)>> = vec![];
        loop {
            match reader.read_event().unwrap() {
                Event::Eof => break,
                Event::Start(e) | Event::Empty(e) => {
                    let attrs: Vec<(String, String)> = e
                        .attributes()
                        .map(|a| {
                            let a = a.unwrap();
                            (
                                String::from_utf8(a.key.as_ref().to_vec()).unwrap(),
                                a.unescape_value().unwrap().into_owned(),
                            )
                        })
                        .collect();
                    match e.name().as_ref() {
                        b"ScalarVariable" => current = attrs.iter().find(|(k, _)| k == "name").unwrap().1.clone(),
                        b"Real" if !current.is_empty() => real_attrs.push((current.clone(), attrs)),
                        b"Unknown" => unknowns.push(attrs),
                        _ => {}
                    }
                }
                _ => {}
            }
        }
        let get = |var: &str, key: &str| -> Option<String> {
            real_attrs
                .iter()
                .find(|(n, _)| n == var)
                .and_then(|(_, a)| a.iter().find(|(k, _)| k == key).map(|(_, v)| v.clone()))
        };
        assert_eq!(get("time", "unit").as_deref(), Some("s"));
        assert_eq!(get("u", "unit").as_deref(), Some("m"));
        assert_eq!(get("u", "min").as_deref(), Some("-1.0"));
        assert_eq!(get("u", "max").as_deref(), Some("INF"));
        assert_eq!(get("T", "unit").as_deref(), Some("degC"));
        assert_eq!(get("k", "unit"), None, "the unit of k comes from its declared type");
        // Every unit used is defined.
        for (_, attrs) in &real_attrs {
            if let Some((_, u)) = attrs.iter().find(|(k, _)| k == "unit") {
                assert!(UNITS.iter().any(|d| d.name == u), "{u}");
            }
        }
        // Outputs y, y0, flag then InitialUnknowns y, kc, flag: `None` (y0, flag's initial entry)
        // omits the attribute, an empty list writes dependencies="" ("depends on nothing").
        let deps: Vec<Option<String>> =
            unknowns.iter().map(|a| a.iter().find(|(k, _)| k == "dependencies").map(|(_, v)| v.clone())).collect();
        assert_eq!(deps, [Some("3".into()), None, Some("".into()), Some("2 3".into()), Some("".into()), None]);
    }

    #[test]
    fn empty_sections_are_omitted() {
        static D: ModelDescription = ModelDescription::new("Empty", "Empty", &[]);
        let xml = model_description_xml(&D);
        assert!(!xml.contains("UnitDefinitions"));
        assert!(!xml.contains("TypeDefinitions"));
        assert!(!xml.contains("DefaultExperiment"));
        assert!(!xml.contains("<Outputs"));
        assert!(xml.contains("<ModelVariables/>"));
        assert!(xml.contains("<ModelStructure/>"));
        // The layer's categories are always there.
        assert!(xml.contains("<Category name=\"logStatusError\""));
        Fmi2ModelDescription::from_str(&xml).unwrap();
    }
}
