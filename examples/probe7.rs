use flipper_lift::model::*;
fn main() {
    let m = Model::new(&ModelParams::default()).unwrap();
    println!("{}", m.table_nodes());
}
